// What waits to be sent to the robot, never blocking the render loop: the newest camera pose in
// one slot (a newer pose replaces an unsent one: newest pose wins), everything else in a FIFO of
// at most Capacity messages (the oldest dropped). Thread-safe: the render thread enqueues, the
// send loop takes.
using System.Collections.Generic;
using System.Threading;

namespace HoloNav.Companion
{
    public class SendQueue
    {
        public int Capacity = 64;
        readonly object gate = new object();
        readonly Queue<string> others = new Queue<string>();
        readonly SemaphoreSlim ready = new SemaphoreSlim(0);
        string pose;
        public long DroppedPoses, DroppedOthers;

        /// A pose message (replaces an unsent pose).
        public void PutPose(string message)
        {
            bool signal;
            lock (gate)
            {
                if (pose != null) ++DroppedPoses;
                signal = pose == null;
                pose = message;
            }
            if (signal) ready.Release();
        }

        public void Put(string message)
        {
            lock (gate)
            {
                others.Enqueue(message);
                if (others.Count > Capacity)
                {
                    others.Dequeue();
                    ++DroppedOthers;
                    return;  // the count of waiting items did not grow: no new signal
                }
            }
            ready.Release();
        }

        /// Waits for the next message (others first: advertise before publish; then the pose).
        public async System.Threading.Tasks.Task<string> TakeAsync(CancellationToken cancel)
        {
            for (;;)
            {
                await ready.WaitAsync(cancel).ConfigureAwait(false);
                lock (gate)
                {
                    if (others.Count > 0) return others.Dequeue();
                    if (pose != null)
                    {
                        string p = pose;
                        pose = null;
                        return p;
                    }
                }
            }
        }

        public void Clear()
        {
            lock (gate)
            {
                others.Clear();
                pose = null;
            }
        }
    }
}
