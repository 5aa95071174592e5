// Reconnection delays: exponential from InitialS to MaxS with +-Jitter (so that many devices do
// not retry in step), reset by a connection that lasted. Times in seconds.
using System;

namespace HoloNav.Companion
{
    public class Backoff
    {
        public double InitialS = 0.5, MaxS = 10.0, Factor = 2.0, Jitter = 0.2;
        int attempts;
        readonly Random random;

        public Backoff(int seed = 0) { random = seed == 0 ? new Random() : new Random(seed); }

        /// The delay before the next attempt.
        public double Next()
        {
            double d = Math.Min(MaxS, InitialS * Math.Pow(Factor, attempts));
            ++attempts;
            return d * (1.0 + Jitter * (2.0 * random.NextDouble() - 1.0));
        }

        public void Reset() { attempts = 0; }
        public int Attempts { get { return attempts; } }
    }
}
