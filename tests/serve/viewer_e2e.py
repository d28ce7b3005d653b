#!/usr/bin/python3
"""The viewer end to end: `fluoray serve` on a free loopback port over the shared data,
the real page driven in headless Chromium (Debian's chromium and chromium-driver through
python3-selenium).

Checks: the first frame appears; a drag changes the picture and the full-quality frame
then equals `fluoray render` of the session's scene (fetched from the API) within
SSIM 0.99; a slider changes the picture; the time slider moves through a 4D file. Saves a
screenshot of the viewer.

usage: viewer_e2e.py FLUORAY DATA_DIR SCREENSHOT.png
Exit 77 (skipped) when the data, Chromium or Selenium are absent.
"""
import base64
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIP = 77
STILL = "neubias_xyzc_16bit__dna_conf_wf.tif"  # 2 channels, 16-bit
SERIES = "napari-stress_ExampleTifSequence.tif"  # 21 time points


def skip(why):
    print("SKIPPED: " + why)
    sys.exit(SKIP)


def main():
    fluoray, data, shot = sys.argv[1], sys.argv[2], sys.argv[3]
    for name in (STILL, SERIES):
        if not os.path.exists(os.path.join(data, name)):
            skip(f"{os.path.join(data, name)} is absent (the shared data folder)")
    chromium = shutil.which("chromium")
    driver_bin = shutil.which("chromedriver")
    if not chromium or not driver_bin:
        skip("Debian's chromium and chromium-driver are not installed")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.common.by import By
    except ImportError:
        skip("python3-selenium is not installed")

    work = tempfile.mkdtemp(prefix="fluoray-e2e-")
    server = subprocess.Popen([fluoray, "serve", data, "--port", "0", "--threads", "2"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    driver = None
    try:
        port = None
        deadline = time.time() + 30
        while time.time() < deadline and port is None:
            line = server.stdout.readline()
            if not line:
                break
            m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
            if m:
                port = int(m.group(1))
        assert port, "fluoray serve did not print its address"
        base = f"http://127.0.0.1:{port}"

        def api(path):
            with urllib.request.urlopen(base + path, timeout=60) as r:
                return json.loads(r.read())

        assert api("/api/health")["status"] == "ok"

        # 0. Malformed HTTP and bodies over the limit are answered (or the connection
        # closed), never fatal: the server still answers afterwards.
        def raw(data, read=True):
            with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
                try:
                    s.sendall(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the server stopped reading: its answer may still be there
                if not read:
                    return b""
                out = b""
                try:
                    while True:
                        chunk = s.recv(65536)
                        if not chunk:
                            break
                        out += chunk
                except (socket.timeout, ConnectionResetError):
                    pass
                return out
        raw(b"\x00\xff garbage \r\n\r\n")
        raw(b"GET /" + b"a" * 20000 + b" HTTP/1.1\r\nHost: localhost\r\n\r\n")
        big = raw(b"POST /api/sessions HTTP/1.1\r\nHost: localhost\r\nContent-Length: 2000000\r\n"
                  b"Connection: close\r\n\r\n" + b"{" * 2000000)
        assert b" 413 " in big.split(b"\r\n", 1)[0], big[:200]
        bad = raw(b"POST /api/sessions HTTP/1.1\r\nHost: localhost\r\nContent-Length: 9\r\n"
                  b"Connection: close\r\n\r\n{\"dataset\"")
        assert b" 400 " in bad.split(b"\r\n", 1)[0] and b'"field":"body"' in bad, bad[:300]
        assert api("/api/health")["status"] == "ok"
        print("malformed requests: answered, server still up")

        opts = webdriver.ChromeOptions()
        opts.binary_location = chromium
        for a in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync", "--no-first-run", "--window-size=1180,760",
                  "--force-device-scale-factor=1", f"--user-data-dir={work}/profile"):
            opts.add_argument(a)
        driver = webdriver.Chrome(service=Service(driver_bin), options=opts)
        driver.set_script_timeout(60)

        def frame_state():
            return driver.execute_script(
                "const c = document.getElementById('view');"
                "return {seq: +(c.dataset.seq || 0), quality: c.dataset.quality || '',"
                " frame: +(c.dataset.frame || 0), full: window.fluorayViewer.fullShown,"
                " w: c.width, h: c.height,"
                " busy: window.fluorayViewer.frameInFlight || window.fluorayViewer.patching ||"
                "       !!window.fluorayViewer.pending || window.fluorayViewer.dirty};")

        def wait_full(after_full=0, timeout=60):
            """Waits for a full-quality frame newer than `after_full` with nothing pending."""
            end = time.time() + timeout
            while time.time() < end:
                s = frame_state()
                if s["full"] > after_full and s["quality"] == "full" and not s["busy"]:
                    time.sleep(0.3)  # let a rest-timer request start if one is due
                    s2 = frame_state()
                    if s2["seq"] == s["seq"] and not s2["busy"]:
                        return s2
                time.sleep(0.05)
            raise AssertionError(f"no full-quality frame within {timeout} s: {frame_state()}")

        def canvas_png():
            url = driver.execute_script("return document.getElementById('view').toDataURL('image/png');")
            return base64.b64decode(url.split(",", 1)[1])

        def save(name, data):
            path = os.path.join(work, name)
            with open(path, "wb") as f:
                f.write(data)
            return path

        def compare(a, b):
            out = subprocess.run([fluoray, "compare", a, b], capture_output=True, text=True)
            # The whole picture and its lit region: the worse of the two.
            values = [float(v) for v in re.findall(r"SSIM ([0-9.]+)", out.stdout)]
            assert values, "fluoray compare printed no SSIM: " + out.stdout + out.stderr
            return min(values)

        # 1. The first frame.
        driver.get(f"{base}/?dataset={STILL}")
        first = wait_full()
        assert first["w"] > 100 and first["h"] > 100, first
        before = canvas_png()
        print(f"first frame: {first['w']}x{first['h']}")

        # 2. A drag turns the volume; the full frame then equals `fluoray render`.
        canvas = driver.find_element(By.ID, "view")
        ActionChains(driver).move_to_element(canvas).click_and_hold().move_by_offset(60, 15) \
            .move_by_offset(60, 25).release().perform()
        dragged = wait_full(first["full"])
        after = canvas_png()
        assert after != before, "the drag did not change the picture"
        sid = driver.execute_script("return window.fluorayViewer.session.id;")
        scene = api(f"/api/sessions/{sid}/scene")
        cam = scene["view"]["camera"]
        assert abs(cam["azimuth"]) > 1 or abs(cam["elevation"]) > 1, cam
        for layer in scene["layers"]:
            for ch in layer["group"]["channels"] if "group" in layer else [layer["channel"]]:
                ch["file"] = os.path.join(os.path.abspath(data), ch["file"])
        scene_path = save("scene.json", json.dumps(scene).encode())
        ref = os.path.join(work, "render.png")
        subprocess.run([fluoray, "render", scene_path, "-o", ref, "--size",
                        f"{dragged['w']}x{dragged['h']}"], check=True, capture_output=True)
        ssim = compare(save("canvas.png", after), ref)
        print(f"drag: azimuth {cam['azimuth']:.1f}, elevation {cam['elevation']:.1f}; "
              f"viewer against fluoray render: SSIM {ssim:.4f}")
        assert ssim >= 0.99, f"SSIM {ssim} < 0.99"

        # 3. A slider changes the picture (channel 0's alpha).
        driver.execute_script(
            "const r = document.querySelector('#channels .channel input[type=range][aria-label=alpha]');"
            "r.value = 0.15; r.dispatchEvent(new Event('input'));")
        wait_full(dragged["full"])
        slid = canvas_png()
        assert slid != after, "the alpha slider did not change the picture"
        alpha = api(f"/api/sessions/{sid}/scene")["layers"][0]["group"]["channels"][0]["alpha"]
        assert abs(alpha - 0.15) < 1e-6, alpha
        print("slider: alpha 0.15 applied")
        before_full = frame_state()["full"]
        driver.execute_script(
            "const r = document.querySelector('#channels .channel input[type=range][aria-label=alpha]');"
            "r.value = 0.7; r.dispatchEvent(new Event('input'));")
        wait_full(before_full)

        # 4. Auto-contrast on channel 1, whose header says 65535 for data reaching 7480:
        # the offset comes down to the data's upper percentile (api/auto_contrast.h).
        before_full = frame_state()["full"]
        dim = canvas_png()
        driver.find_elements(By.CSS_SELECTOR, "#channels .channel button")[1].click()
        wait_full(before_full)
        ch1 = api(f"/api/sessions/{sid}/scene")["layers"][0]["group"]["channels"][1]
        assert ch1["offset"] < 7480 / 65535 + 1e-3 and ch1["offset"] > 0.02, ch1["offset"]
        assert canvas_png() != dim, "auto-contrast did not change the picture"
        print(f"auto-contrast: channel 1 offset {ch1['offset']:.4f}, low {ch1['low']:.4f}")
        driver.execute_script("document.getElementById('panel').scrollTop = 0;")
        time.sleep(0.2)
        driver.save_screenshot(shot)
        print(f"screenshot: {shot}")

        # 5. The time slider moves through a 4D file.
        driver.get(f"{base}/?dataset={SERIES}")
        t0 = wait_full()
        assert not driver.find_element(By.ID, "time-box").get_attribute("hidden")
        frames = []
        pictures = [canvas_png()]
        for t in (5, 12, 20):
            before_full = frame_state()["full"]
            driver.execute_script(
                f"const r = document.getElementById('time'); r.value = {t};"
                "r.dispatchEvent(new Event('input'));")
            s = wait_full(before_full)
            assert s["frame"] == t, s
            frames.append(s["frame"])
            pictures.append(canvas_png())
        sid = driver.execute_script("return window.fluorayViewer.session.id;")
        assert api(f"/api/sessions/{sid}/scene")["view"]["frame"] == 20
        assert len(set(pictures)) == len(pictures), "time points showed the same picture"
        print(f"time slider: time points {frames} shown, each a different picture")
        print("viewer e2e: all checks passed")
    finally:
        if driver:
            driver.quit()
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
