// The rosbridge v2 messages the companion app sends and reads, as JSON (Newtonsoft.Json).
// Poses go out as Unity's raw values with frame_id "holonav_unity" (the bridge converts them:
// docs/formats.md, "The frame rule"); the floor plane and the mesh go out in REP-103, converted
// here. Stamps are ROS 1 (secs, nsecs) on the device clock.
using System;
using System.Collections.Generic;
using Newtonsoft.Json.Linq;

namespace HoloNav.Companion
{
    public static class Messages
    {
        public const string UnityRawFrame = "holonav_unity";

        public static JObject Stamp(double seconds)
        {
            long secs = (long)Math.Floor(seconds);
            long nsecs = Math.Min(999999999L, (long)Math.Round((seconds - secs) * 1e9));
            return new JObject { { "secs", secs }, { "nsecs", nsecs } };
        }

        public static JObject Op(string op, string topic)
        {
            return new JObject { { "op", op }, { "topic", topic } };
        }

        public static JObject Advertise(string topic, string type)
        {
            JObject j = Op("advertise", topic);
            j["type"] = type;
            return j;
        }

        public static JObject Subscribe(string topic, string type, int queueLength)
        {
            JObject j = Op("subscribe", topic);
            j["type"] = type;
            j["queue_length"] = queueLength;
            return j;
        }

        public static JObject Publish(string topic, JObject msg)
        {
            JObject j = Op("publish", topic);
            j["msg"] = msg;
            return j;
        }

        /// geometry_msgs/PoseStamped of the camera, Unity's raw values.
        public static JObject PoseInUnity(double stampS, Vec3 p, Quat q)
        {
            return new JObject {
                { "header", new JObject { { "stamp", Stamp(stampS) }, { "frame_id", UnityRawFrame } } },
                { "pose", new JObject {
                    { "position", new JObject { { "x", p.X }, { "y", p.Y }, { "z", p.Z } } },
                    { "orientation", new JObject { { "x", q.X }, { "y", q.Y }, { "z", q.Z }, { "w", q.W } } } } } };
        }

        /// shape_msgs/Plane in REP-103: a x + b y + c z + d = 0, unit normal up.
        public static JObject Plane(Plane plane)
        {
            return new JObject { { "coef", new JArray(plane.A, plane.B, plane.C, plane.D) } };
        }

        /// std_msgs/String with a SpatialLocatability name ("PositionalTrackingActive", ...).
        public static JObject Tracking(string locatability)
        {
            return new JObject { { "data", locatability } };
        }

        /// shape_msgs/Mesh of REP-103 vertices and index triples.
        public static JObject Mesh(IList<Vec3> vertices, IList<int> indices)
        {
            var vs = new JArray();
            foreach (Vec3 v in vertices) vs.Add(new JObject { { "x", v.X }, { "y", v.Y }, { "z", v.Z } });
            var ts = new JArray();
            for (int i = 0; i + 2 < indices.Count; i += 3)
                ts.Add(new JObject { { "vertex_indices", new JArray(indices[i], indices[i + 1], indices[i + 2]) } });
            return new JObject { { "triangles", ts }, { "vertices", vs } };
        }
    }

    /// A plane a x + b y + c z + d = 0 (REP-103 world frame).
    public struct Plane
    {
        public double A, B, C, D;
        public Plane(double a, double b, double c, double d) { A = a; B = b; C = c; D = d; }
        public Vec3 Normal { get { return new Vec3(A, B, C); } }
        public double Distance(Vec3 p) { return A * p.X + B * p.Y + C * p.Z + D; }
    }
}
