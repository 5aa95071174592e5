// The status panel: connected / pairing / wrong code / robot unreachable / tracking lost, in a
// colour a person reads at a glance, with the core's sentence under it. Polls the core each
// frame (the core's events come from its network tasks, not Unity's thread).
using TMPro;
using UnityEngine;

namespace HoloNav.Companion.Unity
{
    public class StatusPanel : MonoBehaviour
    {
        public HoloNavCompanion companion;
        public TextMeshProUGUI title;
        public TextMeshProUGUI detail;

        void Update()
        {
            CompanionSession s = companion.Session;
            if (s == null) return;
            switch (s.State)
            {
                case CompanionState.Connected: Show("Connected", new Color(0.18f, 0.55f, 0.34f)); break;
                case CompanionState.Pairing: Show("Pairing…", new Color(0.79f, 0.54f, 0.07f)); break;
                case CompanionState.NeedsPairing: Show("Enter the pairing code", new Color(0.18f, 0.42f, 0.87f)); break;
                case CompanionState.WrongCode: Show("Wrong code", new Color(0.75f, 0.22f, 0.17f)); break;
                case CompanionState.TrackingLost: Show("Tracking lost", new Color(0.75f, 0.22f, 0.17f)); break;
                case CompanionState.Unreachable: Show("Robot unreachable", new Color(0.75f, 0.22f, 0.17f)); break;
                default: Show("Connecting…", new Color(0.35f, 0.39f, 0.48f)); break;
            }
            detail.text = s.StatusText;
        }

        void Show(string text, Color color)
        {
            title.text = text;
            title.color = color;
        }
    }
}
