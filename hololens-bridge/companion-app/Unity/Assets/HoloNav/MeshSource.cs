// The spatial mesh from AR Foundation's ARMeshManager to the core: each added or updated surface
// (one MeshFilter per surface) in world coordinates, Unity's raw values; the core converts them,
// tracks what changed, fits the floor and sends the changed surfaces throttled and split.
using System.Collections.Generic;
using UnityEngine;
using UnityEngine.XR.ARFoundation;

namespace HoloNav.Companion.Unity
{
    [RequireComponent(typeof(ARMeshManager))]
    public class MeshSource : MonoBehaviour
    {
        public HoloNavCompanion companion;
        ARMeshManager meshes;

        void OnEnable()
        {
            meshes = GetComponent<ARMeshManager>();
            meshes.meshesChanged += OnMeshesChanged;
        }

        void OnDisable() { meshes.meshesChanged -= OnMeshesChanged; }

        void OnMeshesChanged(ARMeshesChangedEventArgs e)
        {
            foreach (MeshFilter f in e.added) Send(f);
            foreach (MeshFilter f in e.updated) Send(f);
            foreach (MeshFilter f in e.removed) companion.Session.OnMeshSurfaceRemoved(f.name);
        }

        void Send(MeshFilter filter)
        {
            Mesh mesh = filter.sharedMesh;
            if (mesh == null) return;
            var local = new List<Vector3>();
            mesh.GetVertices(local);
            var world = new Vec3[local.Count];
            Transform t = filter.transform;
            for (int i = 0; i < local.Count; ++i)
            {
                Vector3 w = t.TransformPoint(local[i]);
                world[i] = new Vec3(w.x, w.y, w.z);
            }
            // The surface's name carries its TrackableId: stable across updates.
            companion.Session.OnMeshSurface(filter.name, world, mesh.GetTriangles(0));
        }
    }
}
