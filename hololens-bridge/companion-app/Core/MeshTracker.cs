// Which spatial-mesh surfaces changed since they were last sent, and their messages: each
// changed surface as shape_msgs/Mesh (REP-103), split by triangles into pieces whose JSON stays
// under MaxMessageBytes (the bridge refuses larger), at most once every MinIntervalS. A surface
// is a piece of the mesh with a stable id (ARMeshManager's MeshFilter per TrackableId); its
// version is bumped by the glue on every update. Thread-safe.
using System;
using System.Collections.Generic;
using System.Text;
using Newtonsoft.Json.Linq;

namespace HoloNav.Companion
{
    public class MeshTracker
    {
        public int MaxMessageBytes = 4 * 1024 * 1024;  ///< well under the bridge's 32 MiB
        public double MinIntervalS = 2.0;

        class Surface
        {
            public Vec3[] Vertices;
            public int[] Indices;
            public bool Dirty;
        }

        readonly object gate = new object();
        readonly Dictionary<string, Surface> surfaces = new Dictionary<string, Surface>();
        double lastSentS = double.NegativeInfinity;

        /// A surface added or updated: vertices already REP-103 (Frames.UnityToRos).
        public void Update(string id, Vec3[] vertices, int[] indices)
        {
            lock (gate) surfaces[id] = new Surface { Vertices = vertices, Indices = indices, Dirty = true };
        }

        public void Remove(string id)
        {
            lock (gate) surfaces.Remove(id);
        }

        public int DirtyCount
        {
            get { lock (gate) { int n = 0; foreach (var s in surfaces.Values) if (s.Dirty) ++n; return n; } }
        }

        /// The messages (shape_msgs/Mesh bodies) for the surfaces that changed, if MinIntervalS has
        /// passed since the last ones; they are then marked sent.
        public List<JObject> TakeChanged(double nowS)
        {
            var out_ = new List<JObject>();
            lock (gate)
            {
                if (nowS - lastSentS < MinIntervalS) return out_;
                foreach (var s in surfaces.Values)
                {
                    if (!s.Dirty) continue;
                    s.Dirty = false;
                    out_.AddRange(Split(s.Vertices, s.Indices, MaxMessageBytes));
                }
                if (out_.Count > 0) lastSentS = nowS;
            }
            return out_;
        }

        /// One surface as pieces under maxBytes each: triangles in order, each piece with only the
        /// vertices it uses.
        public static List<JObject> Split(Vec3[] vertices, int[] indices, int maxBytes)
        {
            var pieces = new List<JObject>();
            int triangles = indices.Length / 3;
            // About 75 bytes a vertex and 35 a triangle in JSON; start from that and halve a
            // piece that still comes out too large.
            int perPiece = Math.Max(1, (int)(0.8 * maxBytes / (75.0 * 3 + 35.0)));
            for (int start = 0; start < triangles;)
            {
                int count = Math.Min(perPiece, triangles - start);
                for (;;)
                {
                    JObject piece = Piece(vertices, indices, start, count);
                    if (count == 1 || Encoding.UTF8.GetByteCount(piece.ToString(Newtonsoft.Json.Formatting.None)) <= maxBytes)
                    {
                        pieces.Add(piece);
                        break;
                    }
                    count /= 2;
                }
                start += count;
            }
            return pieces;
        }

        static JObject Piece(Vec3[] vertices, int[] indices, int firstTriangle, int count)
        {
            var remap = new Dictionary<int, int>();
            var vs = new List<Vec3>();
            var idx = new List<int>();
            for (int t = firstTriangle; t < firstTriangle + count; ++t)
            {
                for (int k = 0; k < 3; ++k)
                {
                    int v = indices[3 * t + k];
                    int m;
                    if (!remap.TryGetValue(v, out m))
                    {
                        m = vs.Count;
                        remap[v] = m;
                        vs.Add(vertices[v]);
                    }
                    idx.Add(m);
                }
            }
            return Messages.Mesh(vs, idx);
        }
    }
}
