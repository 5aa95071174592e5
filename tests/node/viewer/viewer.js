// The viewer's logic: roslib subscriptions at their defaults, drawn on one canvas. Map frame:
// metres, x right, y up; the robot is an arrow at its foot pose.
import * as ROSLIB from 'roslib';

const canvas = document.getElementById('view');
const info = document.getElementById('info');
const seen = { map: null, foot: [], tf: 0, path: 0 };
window.viewer = seen;  // for the test

const bridge = new URLSearchParams(location.search).get('bridge');
const ros = new ROSLIB.Ros({});
ros.on('connection', () => { info.textContent = 'connected'; });
ros.on('error', (e) => { info.textContent = `error: ${e}`; });
ros.connect(bridge);

let mapImage = null;  // an offscreen canvas of the grid, one pixel a cell

new ROSLIB.Topic({ ros, name: '/map', messageType: 'nav_msgs/OccupancyGrid' }).subscribe((grid) => {
  const { width, height } = grid.info;
  mapImage = new OffscreenCanvas(width, height);
  const ctx = mapImage.getContext('2d');
  const pixels = ctx.createImageData(width, height);
  for (let y = 0; y < height; ++y) {
    for (let x = 0; x < width; ++x) {
      const v = grid.data[y * width + x];  // row 0 is the bottom row
      const grey = v < 0 ? 128 : v >= 65 ? 0 : 255;
      const i = ((height - 1 - y) * width + x) * 4;
      pixels.data.set([grey, grey, grey, 255], i);
    }
  }
  ctx.putImageData(pixels, 0, 0);
  seen.map = grid.info;
  draw();
});
new ROSLIB.Topic({ ros, name: '/holonav/foot_pose', messageType: 'geometry_msgs/PoseStamped' })
  .subscribe((m) => {
    const q = m.pose.orientation;
    const yaw = Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
    seen.foot.push([m.pose.position.x, m.pose.position.y, yaw]);
    if (seen.foot.length > 200) seen.foot.shift();
    draw();
  });
new ROSLIB.Topic({ ros, name: '/tf', messageType: 'tf2_msgs/TFMessage' }).subscribe((m) => {
  if (m.transforms.some((t) => t.header.frame_id === 'map' && t.child_frame_id === 'odom')) seen.tf += 1;
});
new ROSLIB.Topic({ ros, name: '/holonav/path', messageType: 'nav_msgs/Path' }).subscribe(() => { seen.path += 1; });

/// Map metres -> canvas pixels (the map fitted to the canvas).
function toPixel(x, y) {
  const { width, height, resolution, origin } = seen.map;
  const s = Math.min(canvas.width / width, canvas.height / height);
  const cx = (x - origin.position.x) / resolution, cy = (y - origin.position.y) / resolution;
  return [(canvas.width - s * width) / 2 + cx * s, (canvas.height - s * height) / 2 + (height - cy) * s];
}
window.viewerToPixel = toPixel;

function draw() {
  canvas.width = canvas.clientWidth;
  canvas.height = canvas.clientHeight;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#3a4660';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!seen.map) return;
  const { width, height } = seen.map;
  const s = Math.min(canvas.width / width, canvas.height / height);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(mapImage, (canvas.width - s * width) / 2, (canvas.height - s * height) / 2, s * width, s * height);
  const foot = seen.foot.at(-1);
  if (!foot) return;
  const [px, py] = toPixel(foot[0], foot[1]);
  ctx.fillStyle = '#ff0000';
  ctx.beginPath();
  ctx.arc(px, py, 8, 0, 2 * Math.PI);
  ctx.fill();
  ctx.strokeStyle = '#ff0000';
  ctx.lineWidth = 4;
  ctx.beginPath();
  ctx.moveTo(px, py);
  ctx.lineTo(px + 24 * Math.cos(foot[2]), py - 24 * Math.sin(foot[2]));
  ctx.stroke();
  info.textContent = `map ${width}x${height}, robot (${foot[0].toFixed(2)}, ${foot[1].toFixed(2)}), tf ${seen.tf}`;
}
