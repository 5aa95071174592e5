// HoloNav's bridge against a real third-party client: the npm `ws` package (the websocket
// client roslibjs uses), pinned in package-lock.json. It starts `holonav --sim --no-companion`,
// publishes geometry_msgs/PoseStamped the roslibjs way (text frames) and the ROS# way (binary
// frames in 1024-byte fragments), and checks /holonav/device_pose carries the converted pose;
// then it tries bad input and a wrong token, and checks a good client is still served.
//   node --test bridge.test.mjs      (HOLONAV_BIN: the holonav executable)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import WebSocket from 'ws';
import { startHolonav } from './holonav.mjs';

let server, port, token, stamp = 1700000000;

before(async () => {
  let dir;
  ({ proc: server, port, dir } = await startHolonav(['--no-companion', '--seconds', '120']));
  token = readFileSync(join(dir, 'holonav-token'), 'utf8').trim();
});

after(() => server?.kill());

/// Opens a client; resolves once connected (rejects on a refused upgrade).
function connect(path) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}${path}`);
    ws.once('open', () => resolve(ws));
    ws.once('unexpected-response', (_req, res) => reject(new Error(`HTTP ${res.statusCode}`)));
    ws.once('error', reject);
  });
}

/// The next message matching `predicate` (JSON-parsed), within `ms`.
function next(ws, predicate, ms = 3000) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no matching message')), ms);
    const onMessage = (data) => {
      const m = JSON.parse(data.toString());
      if (predicate(m)) {
        clearTimeout(timer);
        ws.off('message', onMessage);
        resolve(m);
      }
    };
    ws.on('message', onMessage);
  });
}

function closed(ws) {
  return new Promise((resolve) => {
    ws.once('close', resolve);
    ws.close();
  });
}

function posePublish(frame = 'holonav_unity', extra = {}) {
  stamp += 1;
  return JSON.stringify({
    op: 'publish', topic: '/hololens/pose', id: `p${stamp}`,
    msg: {
      header: { stamp: { secs: stamp, nsecs: 500000000 }, frame_id: frame },
      pose: { position: { x: 1, y: 2, z: 3 }, orientation: { x: 0, y: 0, z: 0, w: 1 } },
      ...extra,
    },
  });
}

const isDevicePose = (m) => m.op === 'publish' && m.topic === '/holonav/device_pose';
const isError = (m) => m.op === 'status' && m.level === 'error';

test('roslibjs: text frames, converted from Unity', async () => {
  const ws = await connect(`/?token=${token}`);
  ws.send(JSON.stringify({ op: 'subscribe', topic: '/holonav/device_pose', id: 'sub-1' }));
  ws.send(JSON.stringify({ op: 'advertise', topic: '/hololens/pose', type: 'geometry_msgs/PoseStamped' }));
  const reply = next(ws, isDevicePose);
  ws.send(posePublish());
  const m = await reply;
  assert.deepEqual(m.msg.pose.position, { x: 3, y: -1, z: 2 });  // (z, -x, y)
  assert.equal(m.msg.header.stamp.secs, stamp);
  await closed(ws);
});

test('ROS#: binary frames in 1024-byte fragments', async () => {
  const ws = await connect(`/?token=${token}`);
  ws.send(JSON.stringify({ op: 'subscribe', topic: '/holonav/device_pose' }));
  const reply = next(ws, isDevicePose);
  const payload = Buffer.from(posePublish('holonav_unity', { padding: 'x'.repeat(3000) }));  // extra keys are tolerated
  for (let i = 0; i < payload.length; i += 1024) {
    const chunk = payload.subarray(i, i + 1024);
    ws.send(chunk, { binary: true, fin: i + 1024 >= payload.length });
  }
  const m = await reply;
  assert.deepEqual(m.msg.pose.position, { x: 3, y: -1, z: 2 });
  await closed(ws);
});

test('bad input gets an error status, and a good client is still served', async () => {
  await assert.rejects(connect('/?token=00000000000000000000000000000000'), /HTTP 401/);
  const ws = await connect('/');
  ws.send(posePublish());
  assert.match((await next(ws, isError)).msg, /not paired/);
  ws.send(JSON.stringify({ op: 'auth', token }));
  await next(ws, (m) => m.op === 'status' && m.msg === 'authorised');
  ws.send(JSON.stringify({ op: 'subscribe', topic: '/holonav/device_pose' }));
  const bad = [
    ['{not json', /malformed/],
    ['{"op": "publish", "topic": "/hololens/pose", "msg": {"header": {"stamp": {"secs": 1}}, "pose": {"position": {"x": NaN}}}}', /malformed/],
    [JSON.stringify({ op: 'publish', topic: '/hololens/pose', msg: { header: { stamp: { secs: stamp + 100 } }, pose: { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 0 } } } }), /quaternion norm/],
    [JSON.stringify({ op: 'publish', topic: '/hololens/pose', msg: { header: { stamp: { secs: 5 }, frame_id: 'holonav_unity' }, pose: { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } } } }), /not after the last one|quaternion/],
    [JSON.stringify({ op: 'teleport' }), /unknown op/],
    [JSON.stringify({ op: 'publish', topic: '/cmd_vel', msg: {} }), /unknown topic/],
    [posePublish('holonav_unity', { padding: 'x'.repeat(70 * 1024) }), /larger than 65536 bytes/],
  ];
  // A first good pose sets the stamp the backwards one is compared with.
  const first = next(ws, isDevicePose);
  ws.send(posePublish());
  await first;
  for (const [text, expected] of bad) {
    const reply = next(ws, isError);
    ws.send(text);
    assert.match((await reply).msg, expected, text.slice(0, 60));
  }
  const good = next(ws, isDevicePose);
  ws.send(posePublish('world'));  // already REP-103
  assert.deepEqual((await good).msg.pose.position, { x: 1, y: 2, z: 3 });
  await closed(ws);
});
