// A scripted head motion for tests and benchmarks without a HoloLens: the camera nods and turns
// slowly about a point 1.2 m above Unity's origin, as a head on a standing robot would.
using System;

namespace HoloNav.Companion
{
    public static class ScriptedHead
    {
        /// The camera at time t (s): Unity position and rotation.
        public static void At(double t, out Vec3 position, out Quat rotation)
        {
            double yaw = 0.3 * Math.Sin(0.5 * t), pitch = 0.1 * Math.Sin(0.8 * t);
            position = new Vec3(0.02 * Math.Sin(0.5 * t), 1.2 + 0.01 * Math.Sin(0.8 * t), 0.0);
            // Unity: yaw about +y, then pitch about +x (left-handed, as Unity composes them).
            double cy = Math.Cos(yaw / 2), sy = Math.Sin(yaw / 2), cp = Math.Cos(pitch / 2), sp = Math.Sin(pitch / 2);
            rotation = new Quat(cy * sp, sy * cp, -sy * sp, cy * cp);
        }
    }
}
