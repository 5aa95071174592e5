// The floor plane from the spatial mesh, as the head-mounted device sees it: RANSAC over the
// centroids of near-horizontal triangles well below the head (furniture tops and the ceiling
// are left out by the height band; clutter on the floor by the inlier threshold), then a least-
// squares refinement on the inliers. REP-103 world frame (z up). The result's normal points up.
using System;
using System.Collections.Generic;

namespace HoloNav.Companion
{
    public class FloorFitOptions
    {
        /// Triangles whose normal is within this of vertical count (radians; default 15 deg).
        public double MaxTiltRad = 15.0 * Math.PI / 180.0;
        /// The floor is at least this far below the head (m): a table top (0.7-0.8 m) is not.
        public double MinDepthBelowHeadM = 0.9;
        /// ... and at most this far (m): the level below a stairwell is not.
        public double MaxDepthBelowHeadM = 2.2;
        public double InlierDistanceM = 0.02;  ///< RANSAC inlier band
        public int Iterations = 200;
        public int MinInliers = 30;
        public int Seed = 1;                   ///< RANSAC's random draws (repeatable)
    }

    public class FloorFitResult
    {
        public bool Found;
        public string Reason = "";
        public Plane Plane;
        public int Candidates, Inliers;
        public double RmsM;
    }

    public static class FloorFit
    {
        /// `vertices` REP-103, `indices` triples; `headZ` the head's height in the same frame.
        public static FloorFitResult Fit(IList<Vec3> vertices, IList<int> indices, double headZ,
                                         FloorFitOptions options = null)
        {
            options = options ?? new FloorFitOptions();
            var points = new List<Vec3>();
            double cosTilt = Math.Cos(options.MaxTiltRad);
            for (int i = 0; i + 2 < indices.Count; i += 3)
            {
                Vec3 a = vertices[indices[i]], b = vertices[indices[i + 1]], c = vertices[indices[i + 2]];
                Vec3 n = (b - a).Cross(c - a);
                double norm = n.Norm();
                if (norm < 1e-12 || Math.Abs(n.Z) / norm < cosTilt) continue;
                Vec3 centroid = (1.0 / 3.0) * (a + b + c);
                double depth = headZ - centroid.Z;
                if (depth < options.MinDepthBelowHeadM || depth > options.MaxDepthBelowHeadM) continue;
                points.Add(centroid);
            }
            var result = new FloorFitResult { Candidates = points.Count };
            if (points.Count < options.MinInliers)
            {
                result.Reason = string.Format("{0} floor-like triangles below the head (need {1})",
                                              points.Count, options.MinInliers);
                return result;
            }
            var random = new Random(options.Seed);
            Plane best = new Plane();
            int bestCount = -1;
            for (int it = 0; it < options.Iterations; ++it)
            {
                Vec3 p = points[random.Next(points.Count)], q = points[random.Next(points.Count)],
                     r = points[random.Next(points.Count)];
                Vec3 n = (q - p).Cross(r - p);
                double norm = n.Norm();
                if (norm < 1e-9) continue;
                n = (1.0 / norm) * n;
                if (n.Z < 0) n = -1.0 * n;
                if (n.Z < cosTilt) continue;
                var plane = new Plane(n.X, n.Y, n.Z, -n.Dot(p));
                int count = 0;
                foreach (Vec3 x in points) if (Math.Abs(plane.Distance(x)) < options.InlierDistanceM) ++count;
                // Ties go to the lower plane: the floor is under whatever else is flat.
                if (count > bestCount || (count == bestCount && -plane.D / plane.C < -best.D / best.C))
                {
                    best = plane;
                    bestCount = count;
                }
            }
            var inliers = new List<Vec3>();
            foreach (Vec3 x in points) if (Math.Abs(best.Distance(x)) < options.InlierDistanceM) inliers.Add(x);
            if (inliers.Count < options.MinInliers)
            {
                result.Reason = string.Format("no plane holds {0} of the {1} floor-like triangles",
                                              options.MinInliers, points.Count);
                return result;
            }
            result.Plane = Refine(inliers);
            result.Inliers = inliers.Count;
            double sum = 0;
            foreach (Vec3 x in inliers) sum += Math.Pow(result.Plane.Distance(x), 2);
            result.RmsM = Math.Sqrt(sum / inliers.Count);
            result.Found = true;
            return result;
        }

        /// Least squares z = alpha x + beta y + gamma (the floor is never vertical), as a plane
        /// with a unit normal up.
        static Plane Refine(List<Vec3> points)
        {
            double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, sxz = 0, syz = 0, sz = 0;
            int n = points.Count;
            // Centred for conditioning.
            Vec3 mean = new Vec3(0, 0, 0);
            foreach (Vec3 p in points) mean = mean + p;
            mean = (1.0 / n) * mean;
            foreach (Vec3 p0 in points)
            {
                Vec3 p = p0 - mean;
                sxx += p.X * p.X; sxy += p.X * p.Y; syy += p.Y * p.Y;
                sx += p.X; sy += p.Y; sxz += p.X * p.Z; syz += p.Y * p.Z; sz += p.Z;
            }
            double det = sxx * syy - sxy * sxy;
            double alpha = 0, beta = 0;
            if (Math.Abs(det) > 1e-12)
            {
                alpha = (sxz * syy - syz * sxy) / det;
                beta = (syz * sxx - sxz * sxy) / det;
            }
            Vec3 normal = new Vec3(-alpha, -beta, 1.0);
            double norm = normal.Norm();
            normal = (1.0 / norm) * normal;
            return new Plane(normal.X, normal.Y, normal.Z, -normal.Dot(mean));
        }
    }
}
