// A rosbridge v2 client over System.Net.WebSockets.ClientWebSocket: one connection, a send loop
// draining a SendQueue (the caller never waits on the network), a receive loop that hands each
// message to Received. Text frames; any message size (fragments are reassembled).
using System;
using System.IO;
using System.Net.WebSockets;
using System.Text;
using System.Threading;
using System.Threading.Tasks;
using Newtonsoft.Json.Linq;

namespace HoloNav.Companion
{
    public class RosbridgeClient : IDisposable
    {
        // Small frames at 60 Hz: Nagle's algorithm would hold each pose for the previous one's
        // ACK (Mono's ClientWebSocket opens its socket through the ServicePoint machinery).
        static RosbridgeClient() { System.Net.ServicePointManager.UseNagleAlgorithm = false; }

        readonly ClientWebSocket socket = new ClientWebSocket();
        readonly CancellationTokenSource stop = new CancellationTokenSource();
        public readonly SendQueue Outgoing = new SendQueue();
        /// Every message from the robot (on the receive loop's thread).
        public event Action<JObject> Received;
        public long Sent;

        /// Connects (the URL may carry ?token=...). Errors: the HTTP refusal (401 wrong token, 403
        /// origin, 429 rate-limited) or the network's, as WebSocketException.
        public async Task ConnectAsync(Uri uri, TimeSpan timeout)
        {
            using (var cts = CancellationTokenSource.CreateLinkedTokenSource(stop.Token))
            {
                cts.CancelAfter(timeout);
                await socket.ConnectAsync(uri, cts.Token).ConfigureAwait(false);
            }
        }

        /// Runs the send and receive loops until the connection ends; returns why.
        public async Task<string> RunAsync()
        {
            Task<string> send = SendLoop(), receive = ReceiveLoop();
            Task<string> first = await Task.WhenAny(send, receive).ConfigureAwait(false);
            stop.Cancel();
            return first.Result;
        }

        async Task<string> SendLoop()
        {
            try
            {
                for (;;)
                {
                    string message = await Outgoing.TakeAsync(stop.Token).ConfigureAwait(false);
                    byte[] bytes = Encoding.UTF8.GetBytes(message);
                    await socket.SendAsync(new ArraySegment<byte>(bytes), WebSocketMessageType.Text, true,
                                           stop.Token).ConfigureAwait(false);
                    Interlocked.Increment(ref Sent);
                }
            }
            catch (OperationCanceledException) { return "closed"; }
            catch (Exception e) { return "send failed: " + e.Message; }
        }

        async Task<string> ReceiveLoop()
        {
            var buffer = new byte[64 * 1024];
            try
            {
                for (;;)
                {
                    using (var message = new MemoryStream())
                    {
                        WebSocketReceiveResult r;
                        do
                        {
                            r = await socket.ReceiveAsync(new ArraySegment<byte>(buffer), stop.Token)
                                    .ConfigureAwait(false);
                            if (r.MessageType == WebSocketMessageType.Close) return "the robot closed the connection";
                            message.Write(buffer, 0, r.Count);
                        } while (!r.EndOfMessage);
                        JObject j;
                        try { j = JObject.Parse(Encoding.UTF8.GetString(message.ToArray())); }
                        catch (Exception) { continue; }  // not ours to judge: skip it
                        var handler = Received;
                        if (handler != null) handler(j);
                    }
                }
            }
            catch (OperationCanceledException) { return "closed"; }
            catch (Exception e) { return "connection lost: " + e.Message; }
        }

        public void Send(JObject message) { Outgoing.Put(message.ToString(Newtonsoft.Json.Formatting.None)); }
        public void SendPose(JObject message) { Outgoing.PutPose(message.ToString(Newtonsoft.Json.Formatting.None)); }

        public void Dispose()
        {
            stop.Cancel();
            try { socket.Abort(); } catch (Exception) { }
            socket.Dispose();
        }
    }
}
