// Unit tests of the companion app's core (NUnit 2.6, Debian's nunit-console under Mono).
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using HoloNav.Companion;
using Newtonsoft.Json.Linq;
using NUnit.Framework;

namespace HoloNav.Companion.Tests
{
    [TestFixture]
    public class FramesTests
    {
        [Test]
        public void UnityToRosIsTheBridgesConversion()
        {
            // The same vectors as the bridge's C++ test (tests/unit/bridge_protocol_test.cc).
            Vec3 r = Frames.UnityToRos(new Vec3(1, 2, 3));
            Assert.AreEqual(new[] { 3.0, -1.0, 2.0 }, new[] { r.X, r.Y, r.Z });
            // A turn to the left in Unity (about +y by -90 deg) is a turn to the left about ROS +z.
            double s = Math.Sin(-Math.PI / 4), c = Math.Cos(-Math.PI / 4);
            Quat q = Frames.UnityToRos(new Quat(0, s, 0, c));
            Assert.AreEqual(-s, q.Z, 1e-12);
            Assert.AreEqual(c, q.W, 1e-12);
            var rnd = new Random(3);
            for (int i = 0; i < 100; ++i)
            {
                var v = new Vec3(rnd.NextDouble(), rnd.NextDouble() - 2, rnd.NextDouble() * 5);
                Vec3 back = Frames.RosToUnity(Frames.UnityToRos(v));
                Assert.Less((back - v).Norm(), 1e-15);
                var u = new Quat(rnd.NextDouble(), rnd.NextDouble(), rnd.NextDouble(), rnd.NextDouble());
                Quat b = Frames.RosToUnity(Frames.UnityToRos(u));
                Assert.AreEqual(new[] { u.X, u.Y, u.Z, u.W }, new[] { b.X, b.Y, b.Z, b.W });
            }
        }

        [Test]
        public void PosesGoOutRawWithTheFrameTheBridgeConverts()
        {
            JObject m = Messages.PoseInUnity(12.25, new Vec3(1, 2, 3), Quat.Identity);
            Assert.AreEqual("holonav_unity", (string)m["header"]["frame_id"]);
            Assert.AreEqual(12, (long)m["header"]["stamp"]["secs"]);
            Assert.AreEqual(250000000, (long)m["header"]["stamp"]["nsecs"]);
            Assert.AreEqual(2.0, (double)m["pose"]["position"]["y"]);
            Assert.AreEqual(999999999, (long)Messages.Stamp(1.9999999999)["nsecs"], "never 1e9 nsecs");
        }
    }

    [TestFixture]
    public class FloorFitTests
    {
        /// A square patch of triangles on the plane z = z0 + tx x + ty y, vertex noise `noise`.
        static void Patch(List<Vec3> vs, List<int> idx, double x0, double y0, double size, double z0,
                          double tx, double ty, double noise, Random rnd, int n = 10)
        {
            int first = vs.Count;
            for (int i = 0; i <= n; ++i)
                for (int j = 0; j <= n; ++j)
                {
                    double x = x0 + size * i / n, y = y0 + size * j / n;
                    double e = noise * (rnd.NextDouble() * 2 - 1);
                    vs.Add(new Vec3(x, y, z0 + tx * x + ty * y + e));
                }
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j)
                {
                    int a = first + i * (n + 1) + j, b = a + n + 1;
                    idx.AddRange(new[] { a, b, a + 1, a + 1, b, b + 1 });
                }
        }

        [Test]
        public void FindsATiltedFloorUnderTablesBoxesAndClutter()
        {
            foreach (int seed in new[] { 1, 2, 3, 4, 5 })
            {
                var rnd = new Random(seed);
                var vs = new List<Vec3>();
                var idx = new List<int>();
                double tilt = 0.015;  // about 0.9 degrees, as an uneven floor or a tilted device frame
                Patch(vs, idx, -3, -3, 6, -1.6, tilt, -0.5 * tilt, 0.004, rnd, 30);  // the floor, 4 mm noise
                Patch(vs, idx, 0.5, 0.5, 1.2, -0.85, 0, 0, 0.002, rnd);  // a table top (0.75 m)
                Patch(vs, idx, -2, 1, 0.5, -1.2, 0, 0, 0.002, rnd);      // a box top (0.4 m)
                Patch(vs, idx, 1, -2, 0.8, -1.55, 0, 0, 0.002, rnd);     // a rug 5 cm high
                Patch(vs, idx, -3, -3, 6, 1.0, 0, 0, 0.002, rnd);        // the ceiling
                var fit = FloorFit.Fit(vs, idx, 0.0);
                Assert.IsTrue(fit.Found, fit.Reason);
                Vec3 n = fit.Plane.Normal;
                var truth = new Vec3(-tilt, 0.5 * tilt, 1.0);
                truth = (1.0 / truth.Norm()) * truth;
                double angle = Math.Acos(Math.Min(1.0, n.Dot(truth)));
                Assert.Less(angle, 0.002, "normal off by {0} rad (seed {1})", angle, seed);
                // Height under the head (0, 0): the floor is at z = -1.6 there.
                Assert.AreEqual(1.6, fit.Plane.D / fit.Plane.C, 0.003, "seed " + seed);
                Assert.Less(fit.RmsM, 0.006);
            }
        }

        [Test]
        public void RefusesWhenThereIsNoFloorBelowTheHead()
        {
            var vs = new List<Vec3>();
            var idx = new List<int>();
            Patch(vs, idx, 0, 0, 1, -0.7, 0, 0, 0.001, new Random(1));  // a table only
            var fit = FloorFit.Fit(vs, idx, 0.0);
            Assert.IsFalse(fit.Found);
            StringAssert.Contains("floor-like triangles", fit.Reason);
        }
    }

    [TestFixture]
    public class MeshTests
    {
        [Test]
        public void ASurfaceIsSplitUnderTheLimitWithEveryTriangleIntact()
        {
            var rnd = new Random(2);
            int n = 60;
            var vs = new List<Vec3>();
            var idx = new List<int>();
            for (int i = 0; i <= n; ++i) for (int j = 0; j <= n; ++j) vs.Add(new Vec3(i * 0.05, j * 0.05, rnd.NextDouble()));
            for (int i = 0; i < n; ++i) for (int j = 0; j < n; ++j) { int a = i * (n + 1) + j, b = a + n + 1; idx.AddRange(new[] { a, b, a + 1, a + 1, b, b + 1 }); }
            const int limit = 64 * 1024;
            List<JObject> pieces = MeshTracker.Split(vs.ToArray(), idx.ToArray(), limit);
            Assert.Greater(pieces.Count, 1);
            var seen = new HashSet<string>();
            foreach (JObject p in pieces)
            {
                Assert.LessOrEqual(System.Text.Encoding.UTF8.GetByteCount(p.ToString(Newtonsoft.Json.Formatting.None)), limit);
                var pv = (JArray)p["vertices"];
                foreach (JObject t in (JArray)p["triangles"])
                {
                    var k = ((JArray)t["vertex_indices"]).Select(x => (int)x).ToArray();
                    seen.Add(string.Join(";", k.Select(i => string.Format("{0:F4},{1:F4},{2:F6}", (double)pv[i]["x"], (double)pv[i]["y"], (double)pv[i]["z"]))));
                }
            }
            Assert.AreEqual(idx.Count / 3, seen.Count, "every triangle once, with its own vertices");
        }

        [Test]
        public void OnlyChangedSurfacesGoOutAndNotMoreOftenThanTheInterval()
        {
            var tracker = new MeshTracker { MinIntervalS = 2.0 };
            var tri = new[] { new Vec3(0, 0, 0), new Vec3(1, 0, 0), new Vec3(0, 1, 0) };
            tracker.Update("a", tri, new[] { 0, 1, 2 });
            tracker.Update("b", tri, new[] { 0, 1, 2 });
            Assert.AreEqual(2, tracker.TakeChanged(10.0).Count);
            Assert.AreEqual(0, tracker.TakeChanged(10.5).Count, "nothing changed");
            tracker.Update("a", tri, new[] { 0, 2, 1 });
            Assert.AreEqual(0, tracker.TakeChanged(11.0).Count, "throttled");
            Assert.AreEqual(1, tracker.TakeChanged(12.1).Count, "only a");
        }
    }

    [TestFixture]
    public class ConnectionPartsTests
    {
        [Test]
        public void BackoffGrowsToItsCapWithBoundedJitterAndResets()
        {
            var b = new Backoff(7);
            double last = 0;
            for (int i = 0; i < 4; ++i)
            {
                double d = b.Next();
                double nominal = 0.5 * Math.Pow(2, i);
                Assert.That(d, Is.InRange(0.8 * nominal, 1.2 * nominal));
                Assert.Greater(d, last * 0.6);
                last = d;
            }
            for (int i = 0; i < 10; ++i) Assert.LessOrEqual(b.Next(), 12.0);
            b.Reset();
            Assert.Less(b.Next(), 0.61);
        }

        [Test]
        public void TheNewestPoseWinsAndOtherMessagesKeepTheirOrder()
        {
            var q = new SendQueue { Capacity = 3 };
            q.Put("advertise");
            for (int i = 0; i < 100; ++i) q.PutPose("pose " + i);
            q.Put("tracking");
            var cancel = new System.Threading.CancellationTokenSource(2000).Token;
            Assert.AreEqual("advertise", q.TakeAsync(cancel).Result);
            Assert.AreEqual("tracking", q.TakeAsync(cancel).Result);
            Assert.AreEqual("pose 99", q.TakeAsync(cancel).Result);
            Assert.AreEqual(99, q.DroppedPoses);
            for (int i = 0; i < 5; ++i) q.Put("m" + i);
            Assert.AreEqual("m2", q.TakeAsync(cancel).Result, "capacity 3: the oldest two dropped");
        }

        [Test]
        public void TokensArePerRobotAndSurviveARestart()
        {
            string dir = Path.Combine(Path.GetTempPath(), "holonav-tokens-" + Guid.NewGuid());
            string file = Path.Combine(dir, "tokens.json");
            new TokenStore(file).Put("pepper.local:9090", "aa");
            new TokenStore(file).Put("10.0.0.2:9090", "bb");
            var again = new TokenStore(file);
            Assert.AreEqual("aa", again.Get("pepper.local:9090"));
            Assert.AreEqual("bb", again.Get("10.0.0.2:9090"));
            again.Forget("pepper.local:9090");
            Assert.IsNull(new TokenStore(file).Get("pepper.local:9090"));
            File.WriteAllText(file, "{ not json");
            Assert.IsNull(new TokenStore(file).Get("10.0.0.2:9090"), "a broken file means pairing again");
            Directory.Delete(dir, true);
        }

        [Test]
        public void PairingTakesACodeOrTheQrUrlAndRefusesAnythingElse()
        {
            string file = Path.Combine(Path.GetTempPath(), "holonav-tokens-" + Guid.NewGuid() + ".json");
            var session = new CompanionSession(new CompanionOptions(), new TokenStore(file));
            Assert.AreEqual(CompanionState.NeedsPairing, session.State);
            StringAssert.Contains("6 digits", session.Pair("12345"));
            Assert.AreEqual("", session.Pair("123456"));
            Assert.AreEqual("", session.Pair("ws://pepper.local:9091/?token=00ff"));
            Assert.AreEqual("pepper.local:9091", session.Robot);
            Assert.AreEqual("00ff", new TokenStore(file).Get("pepper.local:9091"));
            StringAssert.Contains("no token", session.Pair("ws://pepper.local:9091/"));
            File.Delete(file);
        }
    }
}
