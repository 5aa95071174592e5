// Editor menu: HoloNav > Create Companion Scene builds the app's one scene (AR session, XR
// origin with the camera and ARMeshManager, the companion, the status panel) and saves it to
// Assets/Scenes/Companion.unity; HoloNav > Build UWP ARM64 sets the player for HoloLens 2 and
// builds a Visual Studio solution into Build/ (then build and deploy it from Visual Studio, or
// make an .appx for the Device Portal: README, "HoloLens 2").
using TMPro;
using UnityEditor;
using UnityEditor.SceneManagement;
using UnityEngine;
using UnityEngine.UI;
using UnityEngine.XR.ARFoundation;

namespace HoloNav.Companion.Unity.Editor
{
    public static class CompanionSetup
    {
        const string ScenePath = "Assets/Scenes/Companion.unity";

        [MenuItem("HoloNav/Create Companion Scene")]
        public static void CreateScene()
        {
            var scene = EditorSceneManager.NewScene(NewSceneSetup.EmptyScene, NewSceneMode.Single);
            new GameObject("AR Session", typeof(ARSession));
            var origin = new GameObject("XR Origin");
            var cameraObject = new GameObject("Main Camera", typeof(Camera), typeof(ARCameraManager));
            cameraObject.tag = "MainCamera";
            cameraObject.transform.SetParent(origin.transform, false);
            var camera = cameraObject.GetComponent<Camera>();
            camera.clearFlags = CameraClearFlags.SolidColor;
            camera.backgroundColor = Color.clear;  // HoloLens: black is transparent
            camera.nearClipPlane = 0.1f;

            var companionObject = new GameObject("HoloNav Companion");
            var companion = companionObject.AddComponent<HoloNavCompanion>();
            var meshObject = new GameObject("Spatial Mesh", typeof(ARMeshManager));
            meshObject.transform.SetParent(origin.transform, false);
            meshObject.AddComponent<MeshSource>().companion = companion;

            // A world-space panel 1.5 m ahead: state, detail, and the code entry.
            var canvasObject = new GameObject("Status Panel", typeof(Canvas), typeof(CanvasScaler), typeof(GraphicRaycaster));
            var canvas = canvasObject.GetComponent<Canvas>();
            canvas.renderMode = RenderMode.WorldSpace;
            canvasObject.transform.position = new Vector3(0, 0, 1.5f);
            canvasObject.transform.localScale = Vector3.one * 0.001f;
            ((RectTransform)canvasObject.transform).sizeDelta = new Vector2(600, 300);
            var panel = canvasObject.AddComponent<StatusPanel>();
            panel.companion = companion;
            panel.title = Text(canvasObject, "Title", 56, new Vector2(0, 80));
            panel.detail = Text(canvasObject, "Detail", 28, new Vector2(0, 0));
            var pairing = canvasObject.AddComponent<PairingInput>();
            pairing.companion = companion;
            pairing.hint = Text(canvasObject, "Hint", 24, new Vector2(0, -120));
            var button = new GameObject("Enter code", typeof(RectTransform), typeof(Image), typeof(Button));
            button.transform.SetParent(canvasObject.transform, false);
            ((RectTransform)button.transform).anchoredPosition = new Vector2(0, -70);
            ((RectTransform)button.transform).sizeDelta = new Vector2(260, 60);
            UnityEditor.Events.UnityEventTools.AddPersistentListener(button.GetComponent<Button>().onClick, pairing.OpenKeyboard);
            Text(button, "Label", 28, Vector2.zero).text = "Enter code";

            System.IO.Directory.CreateDirectory("Assets/Scenes");
            EditorSceneManager.SaveScene(scene, ScenePath);
            EditorBuildSettings.scenes = new[] { new EditorBuildSettingsScene(ScenePath, true) };
        }

        static TextMeshProUGUI Text(GameObject parent, string name, float size, Vector2 at)
        {
            var o = new GameObject(name, typeof(RectTransform), typeof(TextMeshProUGUI));
            o.transform.SetParent(parent.transform, false);
            var rect = (RectTransform)o.transform;
            rect.anchoredPosition = at;
            rect.sizeDelta = new Vector2(580, 70);
            var text = o.GetComponent<TextMeshProUGUI>();
            text.fontSize = size;
            text.alignment = TextAlignmentOptions.Center;
            return text;
        }

        [MenuItem("HoloNav/Build UWP ARM64")]
        public static void BuildUwp()
        {
            EditorUserBuildSettings.SwitchActiveBuildTarget(BuildTargetGroup.WSA, BuildTarget.WSAPlayer);
            EditorUserBuildSettings.wsaArchitecture = "ARM64";
            EditorUserBuildSettings.wsaUWPBuildType = WSAUWPBuildType.D3D;
            PlayerSettings.productName = "HoloNav Companion";
            PlayerSettings.SetApplicationIdentifier(BuildTargetGroup.WSA, "org.holonav.companion");
            // The app talks to the robot on the local network and reads the spatial mesh.
            PlayerSettings.WSA.SetCapability(PlayerSettings.WSACapability.InternetClientServer, true);
            PlayerSettings.WSA.SetCapability(PlayerSettings.WSACapability.PrivateNetworkClientServer, true);
            PlayerSettings.WSA.SetCapability(PlayerSettings.WSACapability.SpatialPerception, true);
            BuildPipeline.BuildPlayer(new[] { ScenePath }, "Build", BuildTarget.WSAPlayer, BuildOptions.None);
        }
    }
}
