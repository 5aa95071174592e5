// The `ws` package is roslib's Node transport; a browser has WebSocket and never loads it.
export const WebSocket = globalThis.WebSocket;
export default WebSocket;
