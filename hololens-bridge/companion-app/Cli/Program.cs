// holonav-companion: the companion app's core on a PC, for tests and benchmarks: pairs with a
// code (or the QR's URL), keeps the token, streams a scripted head motion at --rate Hz for
// --seconds, and prints its state changes and a summary (JSON on the last line):
//   mono holonav-companion.exe --host 127.0.0.1 --port 9090 [--code 123456 | --url ws://...]
//        [--tokens tokens.json] [--seconds 10] [--rate 60]
using System;
using System.Collections.Generic;
using System.Diagnostics;
using System.Linq;
using System.Threading;
using System.Threading.Tasks;
using HoloNav.Companion;
using Newtonsoft.Json.Linq;

static class Program
{
    static int Main(string[] args)
    {
        var a = new Dictionary<string, string>();
        for (int i = 0; i + 1 < args.Length; i += 2)
        {
            if (!args[i].StartsWith("--")) return Usage("unexpected " + args[i]);
            a[args[i].Substring(2)] = args[i + 1];
        }
        if (args.Length % 2 != 0) return Usage("every option takes a value");
        var options = new CompanionOptions();
        string v;
        if (a.TryGetValue("host", out v)) options.Host = v;
        int port; double seconds = 10, rate = 60;
        if (a.TryGetValue("port", out v)) { if (!int.TryParse(v, out port) || port <= 0 || port > 65535) return Usage("--port"); options.Port = port; }
        if (a.TryGetValue("seconds", out v) && (!double.TryParse(v, out seconds) || seconds <= 0)) return Usage("--seconds must be > 0");
        if (a.TryGetValue("rate", out v) && (!double.TryParse(v, out rate) || rate <= 0 || rate > 1000)) return Usage("--rate must be in (0, 1000]");
        var store = new TokenStore(a.TryGetValue("tokens", out v) ? v : "holonav-companion-tokens.json");
        var session = new CompanionSession(options, store);
        session.StateChanged += (s, text) => Console.WriteLine("state {0}: {1}", s, text);
        string pairWith = a.TryGetValue("code", out v) ? v : a.TryGetValue("url", out v) ? v : null;
        if (pairWith != null) { string bad = session.Pair(pairWith); if (bad != "") return Usage(bad); }
        // Round trips through /holonav/device_pose (the echo of each accepted pose, stamped).
        var sentAt = new Dictionary<long, double>();
        var latencies = new List<double>();
        var clock = Stopwatch.StartNew();
        session.DevicePoseReceived += (m) =>
        {
            var stamp = m["header"]["stamp"];
            long key = (long)stamp["secs"] * 1000 + (long)Math.Round((long)stamp["nsecs"] / 1e6);
            lock (sentAt) { double t; if (sentAt.TryGetValue(key, out t)) latencies.Add(clock.Elapsed.TotalSeconds - t); }
        };
        session.OnTracking("PositionalTrackingActive");
        var cancel = new CancellationTokenSource();
        Task run = session.RunAsync(cancel.Token);
        double start = -1, period = 1.0 / rate;
        long sentWhileConnected = 0;
        while (clock.Elapsed.TotalSeconds < (start < 0 ? 30.0 : start + seconds))
        {
            double now = clock.Elapsed.TotalSeconds;
            if (session.State == CompanionState.WrongCode || session.State == CompanionState.NeedsPairing) break;
            if (start < 0 && session.State == CompanionState.Connected) start = now;
            Vec3 p; Quat q;
            ScriptedHead.At(now, out p, out q);
            double stamp = 1000.0 + Math.Round(now * 1000.0) / 1000.0;  // ms steps: exact echo keys
            lock (sentAt) sentAt[(long)Math.Round(stamp * 1000.0)] = now;
            session.OnCameraPose(stamp, p, q);
            if (start >= 0) ++sentWhileConnected;
            double next = now + period - clock.Elapsed.TotalSeconds;
            if (next > 0) Thread.Sleep(TimeSpan.FromSeconds(next));
        }
        double streamed = start < 0 ? 0 : clock.Elapsed.TotalSeconds - start;
        cancel.Cancel();
        try { run.Wait(2000); } catch (AggregateException) { }
        session.Dispose();
        double[] sorted;
        lock (sentAt) sorted = latencies.OrderBy(x => x).ToArray();
        Func<double, double> pct = (f) => sorted.Length == 0 ? double.NaN : 1000.0 * sorted[Math.Min(sorted.Length - 1, (int)(f * sorted.Length))];
        var summary = new JObject {
            { "state", session.State.ToString() }, { "status", session.StatusText },
            { "seconds_streamed", Math.Round(streamed, 3) }, { "poses_sent", sentWhileConnected },
            { "pose_rate_hz", streamed > 0 ? Math.Round(sentWhileConnected / streamed, 1) : 0.0 },
            { "foot_poses", session.FootPoses }, { "echoes", sorted.Length },
            { "echo_latency_ms_median", Math.Round(pct(0.5), 2) }, { "echo_latency_ms_p95", Math.Round(pct(0.95), 2) } };
        Console.WriteLine(summary.ToString(Newtonsoft.Json.Formatting.None));
        return session.State == CompanionState.WrongCode ? 1 : 0;
    }

    static int Usage(string why)
    {
        Console.Error.WriteLine("holonav-companion: " + why);
        Console.Error.WriteLine("usage: holonav-companion --host H --port P [--code 123456 | --url ws://...] [--tokens F] [--seconds S] [--rate HZ]");
        return 2;
    }
}
