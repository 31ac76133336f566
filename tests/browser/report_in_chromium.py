"""Opens report.html of a small `modalfold run` in headless Chromium, driven through the
DevTools protocol, and checks what a reader sees: no console errors or failed loads, every
image decoded, every link resolving to a file, the WebGL viewer drawing the sheet, and the
step slider changing the picture. Screenshots stay in --artefacts.

Usage: report_in_chromium.py --cli modalfold --scene scene.json --artefacts DIR [--chromium PATH]"""

import argparse
import base64
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path

import websocket  # Debian's python3-websocket

RUN_TIMEOUT_S = 120        # the `modalfold run` of a small sheet takes seconds
BROWSER_START_TIMEOUT_S = 30
BROWSER_STOP_TIMEOUT_S = 10
PROTOCOL_TIMEOUT_S = 30    # any one DevTools command or awaited event
VIEWPORT_WIDTH_PX = 1280
VIEWPORT_MARGIN_PX = 40    # below the viewer, so all of it is inside the viewport
MAX_VIEWPORT_HEIGHT_PX = 8000
# The viewer clears to white; a pixel further than this from white (sum over RGB, of 765)
# is drawn. Antialiased edges count too; the sheet covers far more than the threshold below.
BACKGROUND_TOLERANCE = 24
MIN_SHEET_FRACTION = 0.02   # of the canvas; the initial view fits the sheet in 40 degrees
MIN_CHANGED_FRACTION = 0.005  # pixels the last step changes against the first
CANVAS_INSET_PX = 2         # skip the canvas's CSS border in the analysed clip


class Failure(Exception):
    pass


class DevTools:
    """A DevTools-protocol connection to one page: commands wait for their answer; events
    arriving meanwhile are kept in `events`."""

    def __init__(self, url):
        self._socket = websocket.create_connection(url, timeout=PROTOCOL_TIMEOUT_S, suppress_origin=True)
        self._next_id = 0
        self.events = []

    def close(self):
        self._socket.close()

    def _receive(self):
        message = json.loads(self._socket.recv())
        if "method" in message:
            self.events.append(message)
        return message

    def call(self, method, **params):
        self._next_id += 1
        self._socket.send(json.dumps({"id": self._next_id, "method": method, "params": params}))
        deadline = time.monotonic() + PROTOCOL_TIMEOUT_S
        while time.monotonic() < deadline:
            message = self._receive()
            if message.get("id") == self._next_id:
                if "error" in message:
                    raise Failure(f"{method}: {message['error']}")
                return message.get("result", {})
        raise Failure(f"{method}: no answer within {PROTOCOL_TIMEOUT_S} s")

    def wait_for(self, method, since=0):
        """Until event `method` has arrived, counting only events from index `since` on."""
        deadline = time.monotonic() + PROTOCOL_TIMEOUT_S
        while not any(e["method"] == method for e in self.events[since:]):
            if time.monotonic() > deadline:
                raise Failure(f"no {method} within {PROTOCOL_TIMEOUT_S} s")
            self._receive()

    def evaluate(self, expression):
        """The JSON-serialisable value of an expression (a promise is awaited)."""
        result = self.call("Runtime.evaluate", expression=expression, awaitPromise=True,
                           returnByValue=True)
        if "exceptionDetails" in result:
            raise Failure(f"page script failed: {result['exceptionDetails']}")
        return result["result"].get("value")


def run_report(cli, scene, out_dir):
    argv = [cli, "run", scene, "--out", str(out_dir), "--quiet"]
    result = subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                            timeout=RUN_TIMEOUT_S)
    if result.returncode != 0:
        raise Failure(f"{' '.join(argv)} exited {result.returncode}: {result.stderr.strip()}")
    report = out_dir / "report.html"
    if not report.is_file():
        raise Failure(f"{report} was not written")
    return report


def start_browser(chromium, profile_dir, log_path):
    argv = [chromium, "--headless", "--remote-debugging-port=0", f"--user-data-dir={profile_dir}",
            "--no-first-run", "--no-default-browser-check", "--disable-extensions",
            # WebGL without a GPU: ANGLE on SwiftShader, the software renderer Chromium ships.
            "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            f"--window-size={VIEWPORT_WIDTH_PX},800", "about:blank"]
    if os.geteuid() == 0:
        argv.insert(1, "--no-sandbox")  # Chromium's sandbox refuses to run as root
    with open(log_path, "wb") as log:
        process = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                                   start_new_session=True)
    deadline = time.monotonic() + BROWSER_START_TIMEOUT_S
    while time.monotonic() < deadline:
        match = re.search(r"DevTools listening on ws://([^/\s]+)/", log_path.read_text(errors="replace"))
        if match:
            return process, match.group(1)
        if process.poll() is not None:
            raise Failure(f"chromium exited {process.returncode}: {log_path.read_text(errors='replace')[-2000:]}")
        time.sleep(0.1)
    raise Failure(f"chromium did not open its DevTools port within {BROWSER_START_TIMEOUT_S} s")


def stop_browser(process):
    """SIGTERM to the browser's process group (it started its own session), then SIGKILL."""
    os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=BROWSER_STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def page_socket_url(host):
    with urllib.request.urlopen(f"http://{host}/json/list", timeout=PROTOCOL_TIMEOUT_S) as response:
        targets = json.load(response)
    pages = [t for t in targets if t.get("type") == "page"]
    if not pages:
        raise Failure(f"no page target among {targets}")
    return pages[0]["webSocketDebuggerUrl"]


NEXT_FRAMES = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))"

PAGE_STATE = """(() => {
  const viewer = document.querySelector('.viewer');
  const canvas = viewer && viewer.querySelector('canvas');
  const rect = canvas && canvas.getBoundingClientRect();
  return {
    viewers: document.querySelectorAll('.viewer').length,
    messages: Array.from(document.querySelectorAll('.viewer-message'), m => m.textContent),
    images: Array.from(document.images, i => ({src: i.getAttribute('src'), complete: i.complete,
                                              width: i.naturalWidth})),
    links: Array.from(document.querySelectorAll('a[href]'), a => a.getAttribute('href')),
    canvas: rect && {x: rect.left + window.scrollX, y: rect.top + window.scrollY,
                     width: rect.width, height: rect.height, bottom: rect.bottom + window.scrollY},
    sliderMax: viewer ? Number(viewer.querySelector('input[type=range]').max) : -1,
    label: viewer ? viewer.querySelector('.frame-label').textContent : ''
  };
})()"""

LAST_STEP = """(() => {
  const slider = document.querySelector('.viewer input[type=range]');
  slider.value = slider.max;
  slider.dispatchEvent(new Event('input'));
  return document.querySelector('.viewer .frame-label').textContent;
})()"""

# Decodes two PNG screenshots of the canvas in the page itself (the browser's own decoder)
# and counts drawn pixels of the first and pixels that differ between them.
COMPARE = """(async (first, last, tolerance) => {
  async function pixels(data) {
    const image = new Image();
    image.src = 'data:image/png;base64,' + data;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d');
    context.drawImage(image, 0, 0);
    return context.getImageData(0, 0, image.width, image.height).data;
  }
  const a = await pixels(first), b = await pixels(last);
  let drawn = 0, changed = 0;
  for (let i = 0; i < a.length; i += 4) {
    if (765 - a[i] - a[i + 1] - a[i + 2] > tolerance) ++drawn;
    if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > tolerance) ++changed;
  }
  return {total: a.length / 4, drawn: drawn, changed: changed, same_size: a.length === b.length};
})"""


def screenshot(page, clip=None):
    params = {"format": "png"}
    if clip:
        params["clip"] = dict(clip, scale=1)
    return page.call("Page.captureScreenshot", **params)["data"]


def problems_in(events):
    """Console errors, uncaught exceptions, error log entries and failed loads."""
    found = []
    for event in events:
        method, params = event["method"], event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            found.append("console." + params["type"] + ": " +
                         " ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", [])))
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            found.append("uncaught: " + details.get("exception", {}).get("description", details.get("text", "")))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            found.append(f"log: {entry.get('text')} {entry.get('url', '')}".strip())
        elif method == "Network.loadingFailed":
            found.append(f"load failed: {params.get('errorText')}")
    return found


def local_target(report, href):
    """The file a relative link names, or None for fragments and URLs with a scheme."""
    parsed = urllib.parse.urlsplit(href)
    if parsed.scheme or parsed.netloc or not parsed.path:
        return None
    return report.parent / urllib.parse.unquote(parsed.path)


def check_report(page, report, artefacts):
    for domain in ("Page", "Runtime", "Log", "Network"):
        page.call(f"{domain}.enable")
    navigated = len(page.events)
    page.call("Page.navigate", url=report.as_uri())
    page.wait_for("Page.loadEventFired", since=navigated)
    page.evaluate(NEXT_FRAMES)
    state = page.evaluate(PAGE_STATE)
    if state["viewers"] < 1 or not state["canvas"]:
        raise Failure(f"no viewer canvas in {report}")
    # A viewport tall enough for the first viewer: no scrolling, so page and viewport
    # coordinates agree in the screenshot clip.
    height = int(min(MAX_VIEWPORT_HEIGHT_PX, state["canvas"]["bottom"] + VIEWPORT_MARGIN_PX))
    page.call("Emulation.setDeviceMetricsOverride", width=VIEWPORT_WIDTH_PX, height=height,
              deviceScaleFactor=1, mobile=False)
    page.evaluate(NEXT_FRAMES)
    state = page.evaluate(PAGE_STATE)

    failures = []
    failures += [f"viewer says: {m}" for m in state["messages"] if m.strip()]
    failures += [f"image {i['src']} did not load" for i in state["images"] if not (i["complete"] and i["width"] > 0)]
    if not state["images"]:
        failures.append("the report shows no images")
    for href in state["links"]:
        target = local_target(report, href)
        if target is not None and not (target.is_file() and target.stat().st_size > 0):
            failures.append(f"link {href} resolves to no file ({target})")
    if state["sliderMax"] < 1:
        failures.append(f"the step slider has {state['sliderMax'] + 1} positions, expected several")

    box = state["canvas"]
    clip = {"x": box["x"] + CANVAS_INSET_PX, "y": box["y"] + CANVAS_INSET_PX,
            "width": box["width"] - 2 * CANVAS_INSET_PX, "height": box["height"] - 2 * CANVAS_INSET_PX}
    (artefacts / "report.png").write_bytes(base64.b64decode(screenshot(page)))
    first = screenshot(page, clip)
    first_label = state["label"]
    last_label = page.evaluate(LAST_STEP)
    page.evaluate(NEXT_FRAMES)
    last = screenshot(page, clip)
    (artefacts / "viewer_first_step.png").write_bytes(base64.b64decode(first))
    (artefacts / "viewer_last_step.png").write_bytes(base64.b64decode(last))
    pixels = page.evaluate(f"{COMPARE}({json.dumps(first)}, {json.dumps(last)}, {BACKGROUND_TOLERANCE})")

    if pixels["drawn"] < MIN_SHEET_FRACTION * pixels["total"]:
        failures.append(f"the viewer shows no sheet: {pixels['drawn']} of {pixels['total']} pixels drawn")
    if not pixels["same_size"] or pixels["changed"] < MIN_CHANGED_FRACTION * pixels["total"]:
        failures.append(f"moving the slider to the last step changed {pixels['changed']} of "
                        f"{pixels['total']} pixels")
    if first_label == last_label:
        failures.append(f"the frame label stayed '{first_label}' after moving the slider")
    failures += problems_in(page.events)
    print(f"viewer: {pixels['drawn']} of {pixels['total']} pixels drawn, {pixels['changed']} changed "
          f"by the slider ('{first_label}' -> '{last_label}'); {len(state['images'])} images, "
          f"{len(state['links'])} links")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", required=True, help="the modalfold executable")
    parser.add_argument("--scene", required=True, help="a small scene to run")
    parser.add_argument("--artefacts", required=True, help="folder for the run and the screenshots")
    parser.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    args = parser.parse_args()

    artefacts = Path(args.artefacts).resolve()
    if artefacts.exists():
        shutil.rmtree(artefacts)
    artefacts.mkdir(parents=True)
    started = time.monotonic()
    report = run_report(args.cli, args.scene, artefacts / "run")
    with tempfile.TemporaryDirectory(prefix="modalfold-chromium-") as profile:
        process, host = start_browser(args.chromium, Path(profile), artefacts / "chromium.log")
        try:
            page = DevTools(page_socket_url(host))
            try:
                failures = check_report(page, report, artefacts)
            finally:
                page.close()
        finally:
            stop_browser(process)
    print(f"{time.monotonic() - started:.1f} s; screenshots in {artefacts}")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (Failure, subprocess.TimeoutExpired, OSError, websocket.WebSocketException) as error:
        print("FAIL:", error)
        sys.exit(1)
