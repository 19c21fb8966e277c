#!/usr/bin/env python3
"""A screenshot of a running `tdroute-router view` in headless chromium (the README's and
docs/figures/view-*.png), through chromedriver (W3C WebDriver, standard library only).

    launch_scripts/view_screenshot.py URL OUT.png [--size 1400x900] [--slot K]
        [--zoom F] [--pan DX,DY] [--route X1,Y1,X2,Y2] [--track] [--wait-fade SECONDS]
        [--fade-hold SECONDS] [--settle SECONDS]

--pan DX,DY moves the map's centre by that many CSS pixels, then --zoom F zooms around it;
--route clicks two points (offsets from the map's centre, CSS pixels) to draw a route, and
--track tracks it (the router then replans it on every snapshot); --slot moves the horizon
slider; --wait-fade waits (up to SECONDS) for a replan update that moved a tracked route to a
new path (its previous path is then drawn dashed, fading) and takes the shot then; --fade-hold
keeps such a previous path on the map that long (the page's ?fade=, default 4 s), so the shot
shows it at full strength. The regeneration of docs/figures/view-*.png: docs/VIEW.md,
"Screenshots". Needs chromium and chromedriver (launch_scripts/install_browser.sh).
"""
import argparse, base64, json, shutil, socket, subprocess, sys, time, urllib.request

p = argparse.ArgumentParser()
p.add_argument("url"); p.add_argument("out")
p.add_argument("--size", default="1400x900"); p.add_argument("--slot", type=int)
p.add_argument("--route"); p.add_argument("--track", action="store_true")
p.add_argument("--wait-fade", type=float, default=0); p.add_argument("--fade-hold", type=float)
p.add_argument("--settle", type=float, default=3)
p.add_argument("--zoom", type=float, default=1); p.add_argument("--pan", default="0,0")
a = p.parse_args()
w, h = (int(v) for v in a.size.split("x"))
s = socket.socket(); s.bind(("127.0.0.1", 0)); port = s.getsockname()[1]; s.close()
driver = subprocess.Popen([shutil.which("chromedriver") or "chromedriver", f"--port={port}"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
base = f"http://127.0.0.1:{port}"

def call(method, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(base + path, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.load(r)["value"]

sid = None
try:
    for _ in range(100):
        try:
            if call("GET", "/status")["ready"]: break
        except OSError: time.sleep(0.1)
    sid = call("POST", "/session", {"capabilities": {"alwaysMatch": {"browserName": "chrome",
        "goog:chromeOptions": {"binary": shutil.which("chromium"), "args": ["--headless=new",
        "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--window-size={w},{h}"]}}}})["sessionId"]
    S = f"/session/{sid}"
    js = lambda src: call("POST", S + "/execute/sync", {"script": src, "args": []})
    url = a.url
    if a.fade_hold:
        url += ("&" if "?" in url else "?") + f"fade={a.fade_hold}"
    call("POST", S + "/url", {"url": url})
    until = time.time() + 60
    while time.time() < until and not js("return Number(document.getElementById('snapshot-count').textContent) >= 1"):
        time.sleep(0.2)
    if a.zoom != 1 or a.pan != "0,0":
        dx, dy = (float(v) for v in a.pan.split(","))
        js(f"S.cx += {dx} / S.scale; S.cy -= {dy} / S.scale; S.scale *= {a.zoom}; requestDraw(true); return 1")
    if a.slot is not None:
        js(f"const e = document.getElementById('slot'); e.value = {a.slot}; e.dispatchEvent(new Event('input')); return 1")
    if a.route:
        x1, y1, x2, y2 = (int(v) for v in a.route.split(","))
        el = call("POST", S + "/element", {"using": "css selector", "value": "#map"})
        E = "element-6066-11e4-a52e-4f735466cecf"
        for x, y in ((x1, y1), (x2, y2)):
            call("POST", S + "/actions", {"actions": [{"type": "pointer", "id": "m", "parameters": {"pointerType": "mouse"},
                "actions": [{"type": "pointerMove", "duration": 0, "origin": {E: el[E]}, "x": x, "y": y},
                            {"type": "pointerDown", "button": 0}, {"type": "pointerUp", "button": 0}]}]})
            time.sleep(0.3)
        until = time.time() + 30
        while time.time() < until and js("return document.getElementById('route-result').dataset.status") in ("pending", "none"):
            time.sleep(0.2)
        print("view_screenshot: route", js("return document.getElementById('route-result').textContent"))
        if a.track:
            js("document.getElementById('track').click(); return 1")
    time.sleep(a.settle)
    if a.wait_fade:
        # A fade starts when a push frame brings a tracked route on a path that is not the rest
        # of the one before (docs/VIEW.md, "The page").
        until = time.time() + a.wait_fade
        while time.time() < until and not js("return S.fades.length > 0"):
            time.sleep(0.2)
        if not js("return S.fades.length > 0"):
            sys.exit(f"view_screenshot: no route was replanned onto a new path within {a.wait_fade} s")
        print("view_screenshot: replanned:", js("return S.fades.map((f) => f.key + ' (' + f.path.length + ' nodes)').join(', ')"))
        js("requestDraw(); return 1")
        time.sleep(0.5)
    png = base64.b64decode(call("GET", S + "/screenshot"))
    open(a.out, "wb").write(png)
    print(f"view_screenshot: {a.out} ({len(png)} bytes)")
finally:
    if sid:  # ends the browser too (killing the driver alone would leave it running)
        try: call("DELETE", f"/session/{sid}")
        except OSError: pass
    driver.kill()
