// The companion app's Unity glue: reads the camera and the AR session's tracking each frame and
// hands plain values to the core (HoloNav.Companion, Core/). Never blocks the render loop: the
// core queues what it sends (newest pose wins) and runs its connection on its own tasks.
using System.IO;
using System.Threading;
using UnityEngine;
using UnityEngine.XR.ARFoundation;

namespace HoloNav.Companion.Unity
{
    public class HoloNavCompanion : MonoBehaviour
    {
        [Tooltip("The robot's address (Pepper's IP or name); the QR code's URL sets it too.")]
        public string robotHost = "pepper.local";
        public int bridgePort = 9090;
        public bool useTls = false;

        public CompanionSession Session { get; private set; }
        CancellationTokenSource cancel;
        Camera head;

        void Awake()
        {
            var tokens = new TokenStore(Path.Combine(Application.persistentDataPath, "holonav-tokens.json"));
            Session = new CompanionSession(new CompanionOptions { Host = robotHost, Port = bridgePort, Tls = useTls }, tokens);
            head = Camera.main;
        }

        void OnEnable()
        {
            cancel = new CancellationTokenSource();
            _ = Session.RunAsync(cancel.Token);
        }

        void OnDisable()
        {
            cancel?.Cancel();
            Session.Dispose();
        }

        void Update()
        {
            Session.OnTracking(Locatability(ARSession.state));
            if (head == null) return;
            Transform t = head.transform;
            Vector3 p = t.position;
            Quaternion q = t.rotation;
            Session.OnCameraPose(Time.realtimeSinceStartupAsDouble,
                                 new Vec3(p.x, p.y, p.z), new Quat(q.x, q.y, q.z, q.w));
        }

        /// AR Foundation's session state as Windows' SpatialLocatability names (what the robot
        /// expects on /hololens/tracking).
        static string Locatability(ARSessionState state)
        {
            switch (state)
            {
                case ARSessionState.SessionTracking: return "PositionalTrackingActive";
                case ARSessionState.SessionInitializing: return "PositionalTrackingActivating";
                case ARSessionState.Unsupported:
                case ARSessionState.NeedsInstall:
                case ARSessionState.None: return "Unavailable";
                default: return "PositionalTrackingInhibited";
            }
        }
    }
}
