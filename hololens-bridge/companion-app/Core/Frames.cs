// Unity's frame (left-handed: x right, y up, z forward) to REP-103 (right-handed: x forward,
// y left, z up) and back, exactly as ROS# and the bridge (hololens-bridge/protocol/messages.h)
// convert: position (z, -x, y), quaternion (-qz, qx, -qy, qw).
namespace HoloNav.Companion
{
    /// A 3-vector of doubles (no UnityEngine types in Core).
    public struct Vec3
    {
        public double X, Y, Z;
        public Vec3(double x, double y, double z) { X = x; Y = y; Z = z; }
        public static Vec3 operator -(Vec3 a, Vec3 b) { return new Vec3(a.X - b.X, a.Y - b.Y, a.Z - b.Z); }
        public static Vec3 operator +(Vec3 a, Vec3 b) { return new Vec3(a.X + b.X, a.Y + b.Y, a.Z + b.Z); }
        public static Vec3 operator *(double s, Vec3 a) { return new Vec3(s * a.X, s * a.Y, s * a.Z); }
        public double Dot(Vec3 b) { return X * b.X + Y * b.Y + Z * b.Z; }
        public Vec3 Cross(Vec3 b) { return new Vec3(Y * b.Z - Z * b.Y, Z * b.X - X * b.Z, X * b.Y - Y * b.X); }
        public double Norm() { return System.Math.Sqrt(Dot(this)); }
        public override string ToString() { return string.Format("({0}, {1}, {2})", X, Y, Z); }
    }

    /// A unit quaternion (x, y, z, w).
    public struct Quat
    {
        public double X, Y, Z, W;
        public Quat(double x, double y, double z, double w) { X = x; Y = y; Z = z; W = w; }
        public static Quat Identity { get { return new Quat(0, 0, 0, 1); } }
    }

    public static class Frames
    {
        public static Vec3 UnityToRos(Vec3 u) { return new Vec3(u.Z, -u.X, u.Y); }
        public static Vec3 RosToUnity(Vec3 r) { return new Vec3(-r.Y, r.Z, r.X); }
        public static Quat UnityToRos(Quat u) { return new Quat(-u.Z, u.X, -u.Y, u.W); }
        public static Quat RosToUnity(Quat r) { return new Quat(r.Y, -r.Z, -r.X, r.W); }
    }
}
