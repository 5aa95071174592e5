// The companion app without Unity: pairing and the token store, the connection to the robot's
// bridge with reconnection (backoff), what the user sees (State, StatusText), and the streams:
// /hololens/pose (every camera pose; newest wins when the network lags), /hololens/tracking (on
// every change and after each connect), /hololens/floor (fitted to the mesh about once a
// second), /hololens/mesh (changed surfaces, throttled, split under the size limit). The Unity
// glue calls the On* methods from the render loop; they never block.
using System;
using System.Collections.Generic;
using System.Net.WebSockets;
using System.Threading;
using System.Threading.Tasks;
using Newtonsoft.Json.Linq;

namespace HoloNav.Companion
{
    public enum CompanionState
    {
        NeedsPairing,  ///< no token for this robot: enter the code shown on Pepper's tablet
        Pairing,       ///< exchanging a code
        WrongCode,     ///< the robot refused the code (StatusText says why)
        Connecting,
        Connected,
        TrackingLost,  ///< connected, but the HoloLens is not tracking its position
        Unreachable,   ///< no connection; retrying with backoff
    }

    public class CompanionOptions
    {
        public string Host = "127.0.0.1";
        public int Port = 9090;
        public bool Tls = false;                ///< wss://
        public double ConnectTimeoutS = 3.0;
        public double FloorPeriodS = 1.0;
        public double MeshPeriodS = 2.0;
        public int MaxMeshMessageBytes = 4 * 1024 * 1024;
    }

    public class CompanionSession : IDisposable
    {
        readonly CompanionOptions options;
        readonly TokenStore tokens;
        readonly object gate = new object();
        RosbridgeClient client;
        string pendingCode;
        readonly SemaphoreSlim pairingGiven = new SemaphoreSlim(0);
        string tracking = "PositionalTrackingActivating";
        double headZ = double.NaN;  ///< REP-103 height of the camera (floor fit)
        public readonly MeshTracker Mesh = new MeshTracker();
        public readonly Backoff Backoff = new Backoff();
        public long PosesSent, FootPoses, Connects;

        public CompanionState State { get; private set; }
        public string StatusText { get; private set; }
        public event Action<CompanionState, string> StateChanged;
        /// /holonav/foot_pose and /holonav/status as they arrive (receive thread).
        public event Action<JObject> FootPoseReceived, StatusReceived, DevicePoseReceived;

        public CompanionSession(CompanionOptions options, TokenStore tokens)
        {
            this.options = options;
            this.tokens = tokens;
            Mesh.MaxMessageBytes = options.MaxMeshMessageBytes;
            Mesh.MinIntervalS = options.MeshPeriodS;
            State = tokens.Get(Robot) == null ? CompanionState.NeedsPairing : CompanionState.Connecting;
            StatusText = State == CompanionState.NeedsPairing ? "enter the code shown on Pepper's tablet" : "connecting";
        }

        /// "host:port": the key of this robot's token.
        public string Robot { get { return options.Host + ":" + options.Port; } }

        /// What the user entered: the 6-digit code, or the QR code's URL (ws[s]://host:port/?token=...).
        public string Pair(string codeOrUrl)
        {
            string text = (codeOrUrl ?? "").Trim();
            Uri uri;
            if (Uri.TryCreate(text, UriKind.Absolute, out uri) && (uri.Scheme == "ws" || uri.Scheme == "wss"))
            {
                string token = null;
                foreach (string part in uri.Query.TrimStart('?').Split('&'))
                    if (part.StartsWith("token=")) token = Uri.UnescapeDataString(part.Substring(6));
                if (string.IsNullOrEmpty(token)) return "the URL has no token";
                options.Host = uri.Host;
                options.Port = uri.Port;
                options.Tls = uri.Scheme == "wss";
                tokens.Put(Robot, token);
            }
            else
            {
                if (text.Length != 6 || !IsDigits(text)) return "the code is 6 digits";
                lock (gate) pendingCode = text;
            }
            pairingGiven.Release();
            return "";
        }

        static bool IsDigits(string s) { foreach (char c in s) if (c < '0' || c > '9') return false; return true; }

        void SetState(CompanionState state, string text)
        {
            State = state;
            StatusText = text;
            var handler = StateChanged;
            if (handler != null) handler(state, text);
        }

        // ------------------------------------------------------------------ render-loop inputs

        /// The camera's pose in Unity's world (raw values), stamped on the device clock (s).
        public void OnCameraPose(double stampS, Vec3 unityPosition, Quat unityRotation)
        {
            headZ = Frames.UnityToRos(unityPosition).Z;
            RosbridgeClient c = client;
            if (c == null) return;
            c.SendPose(Messages.Publish("/hololens/pose", Messages.PoseInUnity(stampS, unityPosition, unityRotation)));
            Interlocked.Increment(ref PosesSent);
        }

        /// Windows' SpatialLocatability name.
        public void OnTracking(string locatability)
        {
            if (locatability == tracking) return;
            tracking = locatability;
            SendTracking();
            if (State == CompanionState.Connected || State == CompanionState.TrackingLost) UpdateConnectedState();
        }

        /// A spatial-mesh surface added or changed (Unity's raw vertex values, world frame).
        public void OnMeshSurface(string id, Vec3[] unityVertices, int[] indices)
        {
            var ros = new Vec3[unityVertices.Length];
            for (int i = 0; i < ros.Length; ++i) ros[i] = Frames.UnityToRos(unityVertices[i]);
            // Unity's left-handed winding becomes right-handed's opposite: flip each triangle.
            var flipped = (int[])indices.Clone();
            for (int i = 0; i + 2 < flipped.Length; i += 3) { int t = flipped[i + 1]; flipped[i + 1] = flipped[i + 2]; flipped[i + 2] = t; }
            Mesh.Update(id, ros, flipped);
            lock (gate) { meshVertices[id] = ros; meshIndices[id] = flipped; }
        }

        public void OnMeshSurfaceRemoved(string id)
        {
            Mesh.Remove(id);
            lock (gate) { meshVertices.Remove(id); meshIndices.Remove(id); }
        }

        readonly Dictionary<string, Vec3[]> meshVertices = new Dictionary<string, Vec3[]>();
        readonly Dictionary<string, int[]> meshIndices = new Dictionary<string, int[]>();

        void UpdateConnectedState()
        {
            if (tracking == "PositionalTrackingActive") SetState(CompanionState.Connected, "connected to " + Robot);
            else SetState(CompanionState.TrackingLost, "connected; HoloLens tracking: " + tracking);
        }

        void SendTracking()
        {
            RosbridgeClient c = client;
            if (c != null) c.Send(Messages.Publish("/hololens/tracking", Messages.Tracking(tracking)));
        }

        // ------------------------------------------------------------------------- the loop

        /// Connects, pairs, streams and reconnects until cancelled.
        public async Task RunAsync(CancellationToken cancel)
        {
            while (!cancel.IsCancellationRequested)
            {
                string token = tokens.Get(Robot), code;
                lock (gate) { code = pendingCode; pendingCode = null; }
                if (token == null && code == null)
                {
                    if (State != CompanionState.WrongCode)
                        SetState(CompanionState.NeedsPairing, "enter the code shown on Pepper's tablet");
                    try { await pairingGiven.WaitAsync(cancel).ConfigureAwait(false); } catch (OperationCanceledException) { return; }
                    continue;
                }
                string ended = await ConnectOnce(token, code, cancel).ConfigureAwait(false);
                if (cancel.IsCancellationRequested) return;
                if (ended == null) continue;  // a state the user must act on (wrong code): no wait
                double delay = Backoff.Next();
                SetState(CompanionState.Unreachable, string.Format("robot unreachable ({0}); retrying in {1:0.0} s", ended, delay));
                try { await Task.Delay(TimeSpan.FromSeconds(delay), cancel).ConfigureAwait(false); } catch (OperationCanceledException) { return; }
            }
        }

        /// One connection: null when it ended in a state the user must act on, else why it ended.
        async Task<string> ConnectOnce(string token, string code, CancellationToken cancel)
        {
            string scheme = options.Tls ? "wss" : "ws";
            var uri = new Uri(string.Format("{0}://{1}:{2}/{3}", scheme, options.Host, options.Port,
                                            code == null ? "?token=" + Uri.EscapeDataString(token) : ""));
            SetState(code == null ? CompanionState.Connecting : CompanionState.Pairing,
                     code == null ? "connecting to " + Robot : "pairing with " + Robot);
            var c = new RosbridgeClient();
            try
            {
                await c.ConnectAsync(uri, TimeSpan.FromSeconds(options.ConnectTimeoutS)).ConfigureAwait(false);
            }
            catch (Exception e)
            {
                c.Dispose();
                string why = e.InnerException != null ? e.InnerException.Message : e.Message;
                if (why.Contains("401") || e.Message.Contains("401"))
                {
                    tokens.Forget(Robot);  // the robot has another token now: pair again
                    SetState(CompanionState.NeedsPairing, "the robot refused the stored token: enter a new code");
                    return null;
                }
                return why;
            }
            var paired = new TaskCompletionSource<string>();
            c.Received += (m) => OnMessage(m, paired);
            Task<string> run = c.RunAsync();
            if (code != null)
            {
                c.Send(new JObject { { "op", "auth" }, { "id", "pair" }, { "pairing_code", code } });
                Task done = await Task.WhenAny(paired.Task, run, Task.Delay(TimeSpan.FromSeconds(options.ConnectTimeoutS * 2), cancel)).ConfigureAwait(false);
                if (done != paired.Task || paired.Task.Result != null)
                {
                    string why = done == paired.Task ? paired.Task.Result : "no answer to the pairing code";
                    c.Dispose();
                    SetState(CompanionState.WrongCode, why);
                    return null;
                }
            }
            foreach (var t in new[] { new[] { "/hololens/pose", "geometry_msgs/PoseStamped" },
                                      new[] { "/hololens/floor", "shape_msgs/Plane" },
                                      new[] { "/hololens/tracking", "std_msgs/String" },
                                      new[] { "/hololens/mesh", "shape_msgs/Mesh" } })
                c.Send(Messages.Advertise(t[0], t[1]));
            c.Send(Messages.Subscribe("/holonav/status", "std_msgs/String", 1));
            c.Send(Messages.Subscribe("/holonav/foot_pose", "geometry_msgs/PoseStamped", 10));
            c.Send(Messages.Subscribe("/holonav/device_pose", "geometry_msgs/PoseStamped", 10));
            client = c;
            Interlocked.Increment(ref Connects);
            SendTracking();
            UpdateConnectedState();
            var connectedAt = DateTime.UtcNow;
            using (var periodic = CancellationTokenSource.CreateLinkedTokenSource(cancel))
            {
                Task side = Periodic(c, periodic.Token);
                Task finished = await Task.WhenAny(run, Task.Delay(Timeout.Infinite, cancel)).ConfigureAwait(false);
                periodic.Cancel();
                client = null;
                c.Dispose();
                try { await side.ConfigureAwait(false); } catch (OperationCanceledException) { }
                if ((DateTime.UtcNow - connectedAt).TotalSeconds > 5) Backoff.Reset();
                return finished == run ? run.Result : "stopped";
            }
        }

        void OnMessage(JObject m, TaskCompletionSource<string> paired)
        {
            string op = (string)m["op"];
            if (op == "auth" && m["token"] != null)
            {
                tokens.Put(Robot, (string)m["token"]);
                paired.TrySetResult(null);
                return;
            }
            if (op == "status" && (string)m["id"] == "pair")
            {
                paired.TrySetResult((string)m["msg"]);
                return;
            }
            if (op != "publish") return;
            string topic = (string)m["topic"];
            var msg = m["msg"] as JObject;
            Action<JObject> handler = null;
            if (topic == "/holonav/foot_pose") { Interlocked.Increment(ref FootPoses); handler = FootPoseReceived; }
            else if (topic == "/holonav/status") handler = StatusReceived;
            else if (topic == "/holonav/device_pose") handler = DevicePoseReceived;
            if (handler != null && msg != null) handler(msg);
        }

        /// About once a second: the floor plane; every MeshPeriodS: the changed surfaces.
        async Task Periodic(RosbridgeClient c, CancellationToken cancel)
        {
            var clock = System.Diagnostics.Stopwatch.StartNew();
            while (!cancel.IsCancellationRequested)
            {
                await Task.Delay(TimeSpan.FromSeconds(options.FloorPeriodS), cancel).ConfigureAwait(false);
                var floor = FitFloor();
                if (floor != null && floor.Found) c.Send(Messages.Publish("/hololens/floor", Messages.Plane(floor.Plane)));
                foreach (JObject piece in Mesh.TakeChanged(clock.Elapsed.TotalSeconds))
                    c.Send(Messages.Publish("/hololens/mesh", piece));
            }
        }

        /// The floor under the head from every surface (null before a pose and a mesh).
        public FloorFitResult FitFloor()
        {
            if (double.IsNaN(headZ)) return null;
            var vertices = new List<Vec3>();
            var indices = new List<int>();
            lock (gate)
            {
                foreach (var kv in meshVertices)
                {
                    int offset = vertices.Count;
                    vertices.AddRange(kv.Value);
                    foreach (int i in meshIndices[kv.Key]) indices.Add(offset + i);
                }
            }
            if (indices.Count == 0) return null;
            return FloorFit.Fit(vertices, indices, headZ);
        }

        public void Dispose()
        {
            RosbridgeClient c = client;
            if (c != null) c.Dispose();
        }
    }
}
