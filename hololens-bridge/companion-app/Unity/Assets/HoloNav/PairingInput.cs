// Pairing: the system keyboard for the 6-digit code shown on Pepper's tablet (or a pasted
// connection URL from its QR code); what the core answers ("the code is 6 digits") is shown.
using TMPro;
using UnityEngine;

namespace HoloNav.Companion.Unity
{
    public class PairingInput : MonoBehaviour
    {
        public HoloNavCompanion companion;
        public TextMeshProUGUI hint;
        TouchScreenKeyboard keyboard;

        /// Wired to the panel's "Enter code" button.
        public void OpenKeyboard()
        {
            keyboard = TouchScreenKeyboard.Open("", TouchScreenKeyboardType.Default, false, false, false, false,
                                                "Pairing code or connection URL");
        }

        void Update()
        {
            if (keyboard == null || keyboard.status != TouchScreenKeyboard.Status.Done) return;
            string problem = companion.Session.Pair(keyboard.text);
            hint.text = problem;
            keyboard = null;
        }
    }
}
