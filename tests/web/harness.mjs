// Shared by the browser tests: a static server for build/wasm-release/web on a free port and a
// headless Debian chromium driven by playwright-core, with console errors collected per page.
import http from 'node:http';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

export const webDir = process.env.CASEVAC_WEB_DIR;
export const outputDir = process.env.CASEVAC_TEST_OUTPUT ?? path.join(os.tmpdir(), 'casevac-web-output');
export const chromiumPath = process.env.CASEVAC_CHROMIUM ?? '/usr/bin/chromium';

const types = {
  '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css',
  '.wasm': 'application/wasm', '.json': 'application/json',
};

/// Serves `root` on 127.0.0.1 (a free port); resolves to {url, close}.
export function serve(root = webDir) {
  if (!root) throw new Error('CASEVAC_WEB_DIR is not set (run through ctest)');
  const server = http.createServer((request, response) => {
    const relative = decodeURIComponent(new URL(request.url, 'http://x').pathname);
    const file = path.join(root, relative.endsWith('/') ? `${relative}index.html` : relative);
    if (!file.startsWith(root) || !statSync(file, { throwIfNoEntry: false })?.isFile()) {
      response.writeHead(404).end('not found');
      return;
    }
    response.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
    response.end(readFileSync(file));
  });
  return new Promise((resolve) => {
    server.listen(0, '127.0.0.1', () => resolve({
      url: `http://127.0.0.1:${server.address().port}/`,
      close: () => new Promise((done) => server.close(done)),
    }));
  });
}

/// A headless chromium with a fresh profile (playwright's persistent context owns the
/// --user-data-dir); close() removes the profile.
export async function launch() {
  const profile = mkdtempSync(path.join(os.tmpdir(), 'casevac-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1366, height: 900 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  return {
    context,
    close: async () => {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

/// A page whose console errors and page errors land in page.errors, once the app is ready.
export async function openPage(context, url, viewport = { width: 1366, height: 900 }) {
  const page = await context.newPage();
  await page.setViewportSize(viewport);
  page.errors = [];
  page.on('console', (message) => { if (message.type() === 'error') page.errors.push(message.text()); });
  page.on('pageerror', (error) => page.errors.push(String(error)));
  await page.goto(url);
  await page.waitForFunction(() => window.casevacApp, null, { timeout: 20000 });
  await page.evaluate(() => window.casevacApp.ready);
  return page;
}

/// Waits until the page is idle (no training or replications running, not playing).
export async function idle(page, timeout = 60000) {
  await page.waitForFunction(() => !window.casevacApp.busy && !window.casevacApp.playing, null, { timeout });
}

/// Saves a screenshot into the test output folder.
export async function screenshot(page, name) {
  mkdirSync(outputDir, { recursive: true });
  const file = path.join(outputDir, `${name}.png`);
  await page.screenshot({ path: file, fullPage: false });
  return file;
}
