// The companion core end to end against the real robot side: `holonav --sim --no-companion` on
// loopback (HOLONAV_BIN), where this client is the HoloLens. A pairing code from the HTTP API
// (with the operator key), pairing, a scripted head motion, the device connected and the foot
// pose coming back; the server killed and restarted, and the app back with its stored token;
// a wrong code and a spent one refused with the robot's reason. Waits on conditions, never on
// the clock alone (each wait has a generous deadline for a loaded machine).
using System;
using System.Diagnostics;
using System.IO;
using System.Net;
using System.Net.Sockets;
using System.Text;
using System.Text.RegularExpressions;
using System.Threading;
using System.Threading.Tasks;
using HoloNav.Companion;
using Newtonsoft.Json.Linq;
using NUnit.Framework;

namespace HoloNav.Companion.Tests
{
    [TestFixture]
    public class EndToEndTests
    {
        string stateDir;
        int bridgePort;
        Process holonav;
        string pageUrl;  // http://127.0.0.1:P/ and its operator key
        string key;

        static int FreePort()
        {
            var l = new TcpListener(IPAddress.Loopback, 0);
            l.Start();
            int port = ((IPEndPoint)l.LocalEndpoint).Port;
            l.Stop();
            return port;
        }

        void StartHolonav()
        {
            string bin = Environment.GetEnvironmentVariable("HOLONAV_BIN") ?? "../../../build/module/holonav";
            var info = new ProcessStartInfo(bin, string.Format(
                "--sim --no-companion --port {0} --http-port 0 --state-dir {1} --seconds 600", bridgePort, stateDir))
            { UseShellExecute = false, RedirectStandardOutput = true, RedirectStandardError = true };
            holonav = Process.Start(info);
            var deadline = DateTime.UtcNow.AddSeconds(60);
            for (;;)
            {
                string line = holonav.StandardOutput.ReadLine();
                if (line == null) Assert.Fail("holonav exited: " + holonav.StandardError.ReadToEnd());
                var m = Regex.Match(line, @"open (http://127\.0\.0\.1:\d+/)#key=([0-9a-f]{32})");
                if (m.Success) { pageUrl = m.Groups[1].Value; key = m.Groups[2].Value; break; }
                Assert.Less(DateTime.UtcNow, deadline, "no login URL from holonav");
            }
            // Keep reading its output so that it never blocks on a full pipe.
            var p = holonav;
            Task.Run(() => { while (p.StandardOutput.ReadLine() != null) { } });
        }

        void StopHolonav()
        {
            if (holonav == null || holonav.HasExited) return;
            holonav.Kill();
            holonav.WaitForExit();
        }

        [SetUp]
        public void SetUp()
        {
            stateDir = Path.Combine(Path.GetTempPath(), "holonav-companion-e2e-" + Guid.NewGuid());
            Directory.CreateDirectory(stateDir);
            bridgePort = FreePort();
            StartHolonav();
        }

        [TearDown]
        public void TearDown()
        {
            StopHolonav();
            try { Directory.Delete(stateDir, true); } catch (Exception) { }
        }

        /// A new pairing code, as the page shows it (POST /api/pair with the operator key).
        string PairingCode()
        {
            var request = (HttpWebRequest)WebRequest.Create(pageUrl + "api/pair");
            request.Method = "POST";
            request.ContentType = "application/json";
            request.Headers["Authorization"] = "Bearer " + key;
            request.ContentLength = 0;
            using (var response = (HttpWebResponse)request.GetResponse())
            using (var reader = new StreamReader(response.GetResponseStream(), Encoding.UTF8))
                return (string)JObject.Parse(reader.ReadToEnd())["code"];
        }

        static void WaitFor(Func<bool> condition, double seconds, Func<string> what)
        {
            var deadline = DateTime.UtcNow.AddSeconds(seconds);
            while (!condition())
            {
                if (DateTime.UtcNow > deadline) Assert.Fail("timed out waiting for " + what());
                Thread.Sleep(20);
            }
        }

        /// Streams the scripted head at 60 Hz until cancelled.
        static Task Stream(CompanionSession session, CancellationToken cancel)
        {
            return Task.Run(() =>
            {
                var clock = Stopwatch.StartNew();
                while (!cancel.IsCancellationRequested)
                {
                    double t = clock.Elapsed.TotalSeconds;
                    Vec3 p; Quat q;
                    ScriptedHead.At(t, out p, out q);
                    session.OnCameraPose(500.0 + t, p, q);
                    Thread.Sleep(16);
                }
            });
        }

        [Test]
        public void PairsStreamsAndReconnectsWithItsStoredTokenAfterARestart()
        {
            string tokens = Path.Combine(stateDir, "app-tokens.json");
            var session = new CompanionSession(new CompanionOptions { Port = bridgePort }, new TokenStore(tokens));
            bool deviceConnected = false;
            session.StatusReceived += (m) =>
            {
                var status = JObject.Parse((string)m["data"]);
                deviceConnected = (bool)status["device"]["connected"];
            };
            // The bridge's own conversion of what the app sends: its echo on /holonav/device_pose
            // must be Frames.UnityToRos of the scripted pose at that stamp.
            double worstEcho = -1;
            session.DevicePoseReceived += (m) =>
            {
                var stamp = m["header"]["stamp"];
                double t = (long)stamp["secs"] + (long)stamp["nsecs"] * 1e-9 - 500.0;
                Vec3 p; Quat q;
                ScriptedHead.At(t, out p, out q);
                Vec3 expected = Frames.UnityToRos(p);
                var got = m["pose"]["position"];
                var error = new Vec3((double)got["x"], (double)got["y"], (double)got["z"]) - expected;
                worstEcho = Math.Max(worstEcho, error.Norm());
            };
            session.OnTracking("PositionalTrackingActive");
            var cancel = new CancellationTokenSource();
            session.RunAsync(cancel.Token);
            Task stream = Stream(session, cancel.Token);
            Assert.AreEqual("", session.Pair(PairingCode()));
            WaitFor(() => session.State == CompanionState.Connected, 30, () => session.State + ": " + session.StatusText);
            Assert.IsNotNull(new TokenStore(tokens).Get(session.Robot), "the token is kept");
            WaitFor(() => deviceConnected, 30, () => "the robot to see the device");
            WaitFor(() => Interlocked.Read(ref session.FootPoses) >= 30, 30, () => "foot poses: " + session.FootPoses);
            Assert.That(worstEcho, Is.InRange(0.0, 1e-6), "the bridge converts as Frames.UnityToRos does");

            // The robot goes away: the app says so and retries; back, it connects with its token.
            StopHolonav();
            WaitFor(() => session.State == CompanionState.Unreachable, 30, () => session.State.ToString());
            StringAssert.Contains("unreachable", session.StatusText);
            long footBefore = Interlocked.Read(ref session.FootPoses);
            deviceConnected = false;
            StartHolonav();  // the same state folder: the same bridge token
            WaitFor(() => session.State == CompanionState.Connected && Interlocked.Read(ref session.Connects) == 2, 60,
                    () => session.State + ": " + session.StatusText);
            WaitFor(() => deviceConnected && Interlocked.Read(ref session.FootPoses) > footBefore + 30, 30,
                    () => "foot poses after the restart");
            cancel.Cancel();
            stream.Wait(5000);
            session.Dispose();
        }

        [Test]
        public void AWrongOrSpentCodeIsRefusedWithTheRobotsReason()
        {
            var session = new CompanionSession(new CompanionOptions { Port = bridgePort },
                                               new TokenStore(Path.Combine(stateDir, "other-app.json")));
            session.OnTracking("PositionalTrackingActive");
            var cancel = new CancellationTokenSource();
            session.RunAsync(cancel.Token);
            string good = PairingCode();
            string wrong = good == "000000" ? "111111" : "000000";
            Assert.AreEqual("", session.Pair(wrong));
            WaitFor(() => session.State == CompanionState.WrongCode, 30, () => session.State.ToString());
            StringAssert.Contains("wrong pairing code", session.StatusText);
            // The right code pairs; a second app trying the same (spent) code is told so.
            Assert.AreEqual("", session.Pair(good));
            WaitFor(() => session.State == CompanionState.Connected, 30, () => session.State + ": " + session.StatusText);
            var late = new CompanionSession(new CompanionOptions { Port = bridgePort },
                                            new TokenStore(Path.Combine(stateDir, "late-app.json")));
            late.RunAsync(cancel.Token);
            Assert.AreEqual("", late.Pair(good));
            WaitFor(() => late.State == CompanionState.WrongCode, 30, () => late.State.ToString());
            StringAssert.Contains("no pairing code is valid now", late.StatusText);
            cancel.Cancel();
            session.Dispose();
            late.Dispose();
        }
    }
}
