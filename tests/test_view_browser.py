"""luxel view in a real browser: Debian's Chromium, headless, driven by Selenium through
Debian's chromedriver (given by path, so Selenium Manager never downloads anything).

What the page shows is read back from its canvas (``#view``) and compared with lx.render
for the camera and options the page's last frame reports. Skipped, saying why, when
chromium, chromedriver or selenium is missing.
"""

import base64
import io
import math
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import luxel as lx
from luxel.view import server as view_server
from luxel.view import session as S

webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
W, H = 160, 120
IDS = ("view", "shading", "renderer", "specular", "term", "culling", "status")


def scene():
    s = lx.Scene(ambient=0.15, background=(0.05, 0.05, 0.1))
    s.add(lx.primitives.plane(width=4, depth=4), lx.Material(diffuse=0.5), name="floor",
          transform=lx.transforms.translate(0, -1, 0))
    s.add(lx.primitives.sphere(slices=12, stacks=6),
          lx.Material(diffuse=(0.8, 0.2, 0.2), specular=1, shininess=30), name="ball")
    s.add_light(lx.PointLight(position=(3, 4, 5), intensity=6))
    return s


CAMERA = lx.Camera(eye=(0.5, 1.5, 5), target=(0, 0, 0), fovy=math.radians(40), near=0.5, far=30)


def chrome_options(profile):
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", f"--user-data-dir={profile}",
                 "--window-size=1000,800"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return options


def start_chrome(profile):
    """Debian's headless Chromium under Selenium, or a skip saying what is missing."""
    for path in (CHROMIUM, CHROMEDRIVER):
        if not path.exists():
            pytest.skip(f"{path} is not installed (Debian: apt-get install chromium "
                        f"chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=chrome_options(profile))


@pytest.fixture(scope="module")
def server():
    srv = view_server.ViewServer(scene(), CAMERA, width=W, height=H).start()
    yield srv
    srv.stop()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    driver = start_chrome(tmp_path_factory.mktemp("chromium-profile"))
    driver.set_script_timeout(60)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def page(server, browser):
    browser.get(server.url)
    wait_for(browser, "m && m.format === 'png'")
    return browser


def wait_for(driver, condition, timeout=90):
    """The page's last frame metadata once the JS `condition` on it (m) holds."""
    script = f"const v = window.luxelViewer; const m = v && v.meta; return ({condition}) ? m : null;"
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        meta = driver.execute_script(script)
        if meta:
            return meta
        time.sleep(0.05)
    raise AssertionError(f"the page never showed a frame with {condition}; last: "
                         f"{driver.execute_script('return window.luxelViewer && window.luxelViewer.meta')}")


def shown(driver):
    """The pixels of the page's #view canvas, as the page shows them."""
    url = driver.execute_script("return document.getElementById('view').toDataURL('image/png')")
    data = base64.b64decode(url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def rendered(meta):
    o = meta["options"]
    return lx.render(scene(), S.camera_from(meta["camera"]), W, H, shading=o["shading"],
                     specular=o["specular"], cull_backfaces=o["cull"], samples=o["samples"],
                     edges=o["edges"]).to_uint8()


def test_the_page_loads_without_errors_and_has_its_controls(page):
    for element_id in IDS:
        assert page.find_element(By.ID, element_id).is_displayed(), element_id
    assert page.find_element(By.ID, "view").tag_name == "canvas"
    severe = [e for e in page.get_log("browser") if e["level"] == "SEVERE"]
    assert severe == []
    assert page.execute_script("return window.luxelViewer.errors") == []
    status = page.find_element(By.ID, "status").text
    assert f"{W}×{H}" in status and "triangles" in status and " ms" in status
    keys = page.find_element(By.CSS_SELECTOR, ".lx-keys").get_attribute("textContent")
    assert "flat / Gouraud / Phong" in keys and "save a PNG" in keys


def test_the_image_shown_is_lx_render_for_the_same_camera(page):
    meta = wait_for(page, "m.format === 'png'")
    np.testing.assert_array_equal(meta["camera"]["eye"], CAMERA.eye)
    np.testing.assert_array_equal(shown(page), rendered(meta))


@pytest.mark.parametrize("key, shading", [("1", "flat"), ("2", "gouraud"), ("3", "phong")])
def test_keys_1_2_3_select_the_shading_and_each_image_is_its_render(page, key, shading):
    page.find_element(By.TAG_NAME, "body").click()
    ActionChains(page).send_keys(key).perform()
    meta = wait_for(page, f"m.format === 'png' && m.options.shading === '{shading}'")
    assert page.find_element(By.ID, "shading").get_attribute("value") == shading
    np.testing.assert_array_equal(shown(page), rendered(meta))


def test_a_drag_orbits_and_the_camera_the_server_reports_matches(page):
    before = wait_for(page, "m.format === 'png'")
    pixels_before = shown(page)
    canvas = page.find_element(By.ID, "view")
    ActionChains(page).drag_and_drop_by_offset(canvas, 60, 0).perform()
    meta = wait_for(page, f"m.format === 'png' && m.id > {before['id']} && "
                          f"m.camera.eye[0] !== {before['camera']['eye'][0]}")
    after = shown(page)
    assert np.abs(after.astype(int) - pixels_before).max() > 50  # the picture turned
    np.testing.assert_array_equal(after, rendered(meta))          # ... as the camera says
    o = S.OrbitCamera(S.camera_from(before["camera"]), (0, 0, 0), 1.0)
    o.orbit(60, 0)  # a 60-pixel drag to the right, all of it
    np.testing.assert_allclose(meta["camera"]["eye"], o.eye, atol=1e-9)
    np.testing.assert_allclose(meta["camera"]["target"], before["camera"]["target"])


def test_a_wrong_token_is_refused(server, browser):
    base = f"http://127.0.0.1:{server.port}"
    browser.get(base + "/?token=not-the-token")
    assert "needs the token" in browser.find_element(By.TAG_NAME, "body").text
    browser.get(server.url)
    wait_for(browser, "m")
    outcome = browser.execute_async_script("""
        const done = arguments[arguments.length - 1];
        const ws = new WebSocket(`ws://${location.host}/ws?token=not-the-token`);
        ws.onopen = () => done("opened");
        ws.onclose = () => done("refused");
    """)
    assert outcome == "refused"


def test_the_anywidget_entry_point_draws_the_frames_its_model_sends(page):
    """lx.show's front end is viewer.js's default export: given a model as anywidget
    gives it (on/off/send; custom messages with buffers as DataViews), it says hello,
    builds the same controls (without page ids), draws the frame and acknowledges it."""
    frame = lx.render(scene(), CAMERA, W, H, shading="flat")
    buffer = io.BytesIO()
    frame.to_image().save(buffer, format="PNG")
    meta = {"type": "frame", "id": 7, "format": "png", "preview": False, "save": False,
            "width": W, "height": H, "image_width": W, "image_height": H, "ms": 1.0,
            "triangles": 146, "camera": S.describe_camera(CAMERA), "lights_on": [True],
            "options": {"renderer": "raster", "shading": "flat", "specular": "phong",
                        "cull": True, "term": "combined", "samples": 1, "shadows": True,
                        "edges": False}}
    state = {"type": "state", "terms": ["combined"], "options": meta["options"],
             "lights": [], "materials": [], "width": W, "height": H, "triangles": 146,
             "camera": meta["camera"]}
    result = page.execute_async_script("""
        const [png64, meta, state, done] = arguments;
        (async () => {
          const viewer = await import("/static/viewer.js");
          const handlers = {}, sent = [];
          const model = { on: (name, f) => { handlers[name] = f; }, off() {},
                          send: (m) => sent.push(m) };
          const el = document.createElement("div");
          document.body.append(el);
          viewer.default.render({ model, el });
          const bytes = Uint8Array.from(atob(png64), (c) => c.charCodeAt(0));
          handlers["msg:custom"](state, []);
          handlers["msg:custom"](meta, [new DataView(bytes.buffer)]);
          for (let i = 0; i < 200 && el.luxel.frames < 1; i++) {
            await new Promise((r) => setTimeout(r, 20));
          }
          done({ sent, frames: el.luxel.frames, ids: el.querySelectorAll("[id]").length,
                 shading: el.querySelector("[data-lx=shading]").value,
                 pixels: el.querySelector("canvas").toDataURL("image/png") });
        })().catch((e) => done({ error: String(e) }));
    """, base64.b64encode(buffer.getvalue()).decode(), meta, state)
    assert "error" not in result, result.get("error")
    assert result["frames"] == 1 and result["ids"] == 0 and result["shading"] == "flat"
    assert result["sent"][0] == {"type": "hello"} and {"type": "ack", "frame": 7} in result["sent"]
    drawn = np.asarray(Image.open(io.BytesIO(base64.b64decode(
        result["pixels"].split(",", 1)[1]))).convert("RGB"))
    np.testing.assert_array_equal(drawn, frame.to_uint8())
