// HoloNav's bridge against the stock npm `roslib` client (2.1.0, pinned in package-lock.json),
// left at its defaults, as a new user of roslibjs, Foxglove or an rqt-style web tool would use
// it: the rosapi services they call first, subscribe with roslib's defaults (queue_length 0,
// throttle_rate 0, compression "none"), unsubscribe, advertise and publish in ROS 1 and ROS 2
// form, unadvertise, the latched /map, and a reconnect. `holonav --sim --no-companion`: this
// client is the HoloLens.
//   node --test roslib.test.mjs      (HOLONAV_BIN: the holonav executable)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ROSLIB from 'roslib';
import { startHolonav } from './holonav.mjs';

let server, url;
let stamp = 1700000000;

before(async () => {
  const started = await startHolonav(['--no-companion', '--seconds', '300']);
  server = started.proc;
  const token = readFileSync(join(started.dir, 'holonav-token'), 'utf8').trim();
  url = `ws://127.0.0.1:${started.port}/?token=${token}`;
});

after(() => server?.kill());

/// A connected roslib client.
async function connect() {
  const ros = new ROSLIB.Ros({});
  const opened = new Promise((resolve, reject) => {
    ros.once('connection', resolve);
    ros.once('error', reject);
  });
  await ros.connect(url);
  await opened;
  return ros;
}
const closed = (ros) => new Promise((resolve) => { ros.once('close', resolve); ros.close(); });

/// roslib's callback APIs as promises: resolves with the answer, rejects with the failure.
const ask = (f) => new Promise((resolve, reject) => f(resolve, (e) => reject(new Error(String(e)))));

/// The next `n` messages on a subscribed topic (roslib's defaults).
function messages(ros, name, messageType, n = 1) {
  const topic = new ROSLIB.Topic({ ros, name, messageType });
  return new Promise((resolve) => {
    const got = [];
    const onMessage = (m) => {
      got.push(m);
      if (got.length === n) {
        topic.unsubscribe(onMessage);
        resolve(got);
      }
    };
    topic.subscribe(onMessage);
  });
}

test('rosapi: the services tools call first answer, and an unknown one fails with a reason', async () => {
  const ros = await connect();
  const { topics, types } = await ask((ok, fail) => ros.getTopics(ok, fail));
  for (const t of ['/holonav/device_pose', '/holonav/foot_pose', '/holonav/path', '/holonav/obstacles', '/holonav/status', '/map', '/tf', '/hololens/pose'])
    assert.ok(topics.includes(t), `${t} in ${topics}`);
  assert.equal(types[topics.indexOf('/map')], 'nav_msgs/OccupancyGrid');
  assert.equal(types[topics.indexOf('/holonav/obstacles')], 'nav_msgs/GridCells');
  assert.equal(await ask((ok, fail) => ros.getTopicType('/tf', ok, fail)), 'tf2_msgs/TFMessage');
  const raw = await ask((ok, fail) => ros.getTopicsAndRawTypes(ok, fail));
  const pose = raw.typedefs_full_text[raw.topics.indexOf('/holonav/foot_pose')];
  assert.match(pose, /^std_msgs\/Header header\ngeometry_msgs\/Pose pose\n/);
  assert.match(pose, /\nMSG: geometry_msgs\/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n/);
  // roslib parses these definitions itself: decodeTypeDefs needs the MSG: sections intact.
  const services = await ask((ok, fail) => ros.getServices(ok, fail));
  assert.ok(services.includes('/rosapi/get_time'), services);
  const time = await ask((ok, fail) => new ROSLIB.Service({ ros, name: '/rosapi/get_time', serviceType: 'rosapi/GetTime' })
    .callService({}, ok, fail));
  assert.equal(typeof time.time.secs, 'number');
  await assert.rejects(ask((ok, fail) => new ROSLIB.Service({ ros, name: '/move_base/make_plan', serviceType: 'nav_msgs/GetPlan' })
    .callService({}, ok, fail)), /no service \/move_base\/make_plan/);
  await closed(ros);
});

test('/map is latched: a subscriber with the defaults gets the floor map at once', async () => {
  const ros = await connect();
  const [map] = await messages(ros, '/map', 'nav_msgs/OccupancyGrid');
  assert.equal(map.header.frame_id, 'map');
  assert.ok(map.info.width > 100 && map.info.height > 100);
  assert.equal(map.data.length, map.info.width * map.info.height);
  assert.ok(map.data.includes(100) && map.data.includes(0) && map.data.includes(-1));
  assert.ok(Math.abs(map.info.resolution - 0.1) < 1e-6);
  await closed(ros);
});

test('/holonav/obstacles: nav_msgs/GridCells in the map frame, sent with each status', async () => {
  const ros = await connect();
  const [cells] = await messages(ros, '/holonav/obstacles', 'nav_msgs/GridCells');
  assert.equal(cells.header.frame_id, 'map');
  assert.ok(Math.abs(cells.cell_width - 0.1) < 1e-6 && Math.abs(cells.cell_height - 0.1) < 1e-6);
  assert.ok(Array.isArray(cells.cells));
  for (const c of cells.cells) assert.ok(Number.isFinite(c.x) && Number.isFinite(c.y) && c.z === 0);
  await closed(ros);
});

test('advertise and publish (ROS 1 stamps, raw Unity values) come back converted; unsubscribe stops them', async () => {
  const ros = await connect();
  const pose = new ROSLIB.Topic({ ros, name: '/hololens/pose', messageType: 'geometry_msgs/PoseStamped' });
  pose.advertise();
  const echoes = new ROSLIB.Topic({ ros, name: '/holonav/device_pose', messageType: 'geometry_msgs/PoseStamped' });
  const first = new Promise((resolve) => echoes.subscribe(resolve));
  const publish = (frame, position) => {
    stamp += 1;
    pose.publish({ header: { seq: 0, stamp: { secs: stamp, nsecs: 250000000 }, frame_id: frame },
      pose: { position, orientation: { x: 0, y: 0, z: 0, w: 1 } } });
  };
  // The first publish may race the subscription: publish until the echo comes.
  const timer = setInterval(() => publish('holonav_unity', { x: 1, y: 2, z: 3 }), 50);
  const echo = await first;
  clearInterval(timer);
  assert.deepEqual(echo.pose.position, { x: 3, y: -1, z: 2 });  // Unity (1, 2, 3) -> REP-103
  assert.deepEqual(Object.keys(echo.header.stamp).sort(), ['nsecs', 'secs']);
  assert.equal(echo.header.stamp.nsecs, 250000000);
  echoes.unsubscribe();
  // After the unsubscribe, a second subscriber sees five more echoes and the first none.
  let after = 0;
  echoes.on('message', () => { after += 1; });
  const five = messages(ros, '/holonav/device_pose', 'geometry_msgs/PoseStamped', 5);
  const again = setInterval(() => publish('Unity', { x: 0.5, y: 0.25, z: 1 }), 20);  // ROS#: REP-103
  const got = await five;
  clearInterval(again);
  assert.equal(after, 0);
  assert.deepEqual(got.at(-1).pose.position, { x: 0.5, y: 0.25, z: 1 }, 'frame "Unity" is already REP-103');
  pose.unadvertise();
  await closed(ros);
});

test('a ROS 2 client (sec/nanosec, pkg/msg/Type) gets ROS 2 stamps back; a reconnect is served', async () => {
  for (let round = 0; round < 2; ++round) {  // the second round is the reconnect
    const ros = await connect();
    const pose = new ROSLIB.Topic({ ros, name: '/hololens/pose', messageType: 'geometry_msgs/msg/PoseStamped' });
    const echo = messages(ros, '/holonav/device_pose', 'geometry_msgs/msg/PoseStamped');
    const timer = setInterval(() => {
      stamp += 1;
      pose.publish({ header: { stamp: { sec: stamp, nanosec: 5000 }, frame_id: 'world' },
        pose: { position: { x: 1, y: 2, z: 3 }, orientation: { x: 0, y: 0, z: 0, w: 1 } } });
    }, 50);
    const [m] = await echo;
    clearInterval(timer);
    assert.deepEqual(Object.keys(m.header.stamp).sort(), ['nanosec', 'sec'], JSON.stringify(m.header));
    assert.equal(m.header.seq, undefined, 'ROS 2 headers have no seq');
    assert.deepEqual(m.pose.position, { x: 1, y: 2, z: 3 });
    const time = await ask((ok, fail) => new ROSLIB.Service({ ros, name: '/rosapi/get_time', serviceType: 'rosapi/GetTime' })
      .callService({}, ok, fail));
    assert.equal(typeof time.time.sec, 'number', JSON.stringify(time));
    pose.unadvertise();
    await closed(ros);
  }
});
