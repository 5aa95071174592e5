// Starting `holonav --sim` for the Node tests: a fresh state folder, free ports, and what it
// prints on start (the bridge's port, the page's login URL). The process is the caller's to kill.
import { spawn } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const holonavBin = process.env.HOLONAV_BIN ?? '../../build/module/holonav';

/// Resolves once holonav has printed `until` (a RegExp); gives the process, its state folder,
/// the bridge's port and the match.
export async function startHolonav(args, until = /listens on port (\d+)/) {
  const dir = mkdtempSync(join(tmpdir(), 'holonav-node-'));
  const proc = spawn(holonavBin, ['--sim', '--port', '0', '--http-port', '0', '--state-dir', dir, ...args]);
  let out = '';
  const match = await new Promise((resolve, reject) => {
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(until);
      if (m && /listens on port (\d+)/.test(out)) resolve(m);
    });
    proc.on('exit', (code) => reject(new Error(`holonav exited (${code}): ${out}`)));
  });
  return { proc, dir, port: Number(out.match(/listens on port (\d+)/)[1]), match };
}
