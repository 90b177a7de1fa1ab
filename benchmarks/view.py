"""luxel view in a real browser: frames per second the page draws while the camera orbits.

    python benchmarks/view.py [--seconds 4] [--width 640 --height 480] [--runs 3]

The scene is examples/bunny.yaml (the 69k-triangle Stanford bunny on a floor, three
lights; the mesh from ../shared/data). A headless Debian Chromium (Selenium, through
/usr/bin/chromedriver) opens the viewer and drags across the picture with real pointer
events, a 4-pixel move every 16 ms (a mouse at 60 Hz), for --seconds; the page counts
the frames it decodes and draws. fps = frames drawn during the drag / its duration.
The issue's target is >= 20 fps at 640x480 on a 2-core machine. Not part of the tests.
"""

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import luxel as lx  # noqa: E402
from luxel.cli import pick_camera  # noqa: E402
from luxel.view.server import ViewServer  # noqa: E402

STEP_PIXELS, STEP_MS = 4, 16


def find_data():
    """shared/data beside the repository (or beside the folder of its worktree)."""
    for parent in Path(__file__).resolve().parents:
        if (parent / "shared" / "data" / "bunny").is_dir():
            return parent / "shared" / "data"
    sys.exit("benchmarks/view.py: shared/data (the bunny) not found beside the repository")


def bunny_scene():
    text = (ROOT / "examples" / "bunny.yaml").read_text(encoding="utf-8")
    # The full 69k-triangle scan (the example itself ships the 16k-triangle res2).
    text = text.replace("luxel:bun_zipper_res2.ply", f"{find_data()}/bunny/bun_zipper.ply")
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as fh:
        fh.write(text)
    scene = lx.Scene.from_file(fh.name)
    Path(fh.name).unlink()
    return scene


def chrome(profile):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", f"--user-data-dir={profile}",
                 "--window-size=1000,800"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def wait_frames(driver, n, timeout=900):  # a first frame may compile the kernels
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if (driver.execute_script("return window.luxelViewer && window.luxelViewer.frames")
                or 0) >= n:
            return
        time.sleep(0.05)
    sys.exit("benchmarks/view.py: the page showed no frame")


def orbit(driver, seconds):
    """Drag across the canvas for `seconds`; (frames drawn, seconds the drag took)."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder
    from selenium.webdriver.common.by import By

    canvas = driver.find_element(By.ID, "view")
    steps = int(seconds * 1000 / STEP_MS)
    actions = ActionBuilder(driver, duration=STEP_MS)
    pointer = actions.pointer_action
    pointer.move_to(canvas, -100, 0)
    pointer.pointer_down()
    for i in range(steps):
        direction = 1 if (i // 50) % 2 == 0 else -1  # back and forth, staying on the canvas
        pointer.move_by(direction * STEP_PIXELS, 0)
    pointer.pointer_up()
    start_frames = driver.execute_script("return window.luxelViewer.frames")
    driver.execute_script("window.luxelViewer.t0 = performance.now();")
    actions.perform()
    elapsed_ms, frames = driver.execute_script(
        "return [performance.now() - window.luxelViewer.t0, window.luxelViewer.frames]")
    return frames - start_frames, elapsed_ms / 1000


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    scene = bunny_scene()
    _, camera = pick_camera(scene, "bunny.yaml")
    triangles = sum(node.mesh.triangle_count for node, _, _ in scene.nodes())
    with ViewServer(scene, camera, width=args.width, height=args.height) as server, \
            tempfile.TemporaryDirectory() as profile:
        driver = chrome(profile)
        try:
            driver.get(server.url)
            wait_frames(driver, 1)
            orbit(driver, 1.0)  # warm-up: JPEG frames, the other code paths
            time.sleep(0.5)
            rates = []
            for run in range(args.runs):
                frames, seconds = orbit(driver, args.seconds)
                rates.append(frames / seconds)
                print(f"run {run + 1}: {frames} frames in {seconds:.2f} s = "
                      f"{frames / seconds:.1f} fps")
                time.sleep(0.5)
            status = driver.execute_script("return document.getElementById('status').textContent")
        finally:
            driver.quit()
    print(f"luxel view, bunny ({triangles:,} triangles) {args.width}x{args.height}, orbit in "
          f"headless Chromium: median {statistics.median(rates):.1f} fps "
          f"(min {min(rates):.1f}, max {max(rates):.1f}; target >= 20); last status: {status}")


if __name__ == "__main__":
    main()
