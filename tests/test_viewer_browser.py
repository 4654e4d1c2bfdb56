"""
The viewer's page in a real browser: Debian's Chromium, headless, driven by selenium.

Against a running graph (viewer, collision, kinematics as processes): the page says "no data"
while kinematics is down, draws the dragon from a coil-in run well before the limit (t = 100 s:
benches blue along the spiral, nothing red), shows "no data" again when kinematics stops, and
picks the dragon up from a new kinematics process that plays across the coil-in limit
(412.473838 s, benches 0 and 8), where the touching pair turns red. Pixels are checked at the
bench centres of the kinematics core at the page's own scenario time, mapped with the page's
own metres-to-pixels transform. ``make test`` installs chromium and chromium-driver when they
are missing; without them the test skips and says why. Time bounds are liveness bounds.
"""

import io
import os
import shutil

from graph_helpers import wait_for
import numpy as np
import pytest
from test_viewer import start_kinematics, start_viewer

pytestmark = pytest.mark.graph

LIVENESS_S = 90.0
BODY = (0x2e, 0x86, 0xc1)
TOUCHING = (0xe3, 0x1a, 0x1c)
LIMIT_S = 412.473838


@pytest.fixture
def browser():
    chromium, driver_path = shutil.which('chromium'), shutil.which('chromedriver')
    if not (chromium and driver_path):
        pytest.skip('Debian chromium + chromium-driver not installed (make test installs them '
                    'with apt-get; that failed or was not run here)')
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ('--headless=new', '--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage',
                '--window-size=1000,1100', '--force-device-scale-factor=1',
                '--no-first-run', '--disable-extensions', '--disable-background-networking'):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
    driver.set_page_load_timeout(LIVENESS_S)
    yield driver
    driver.quit()


def view_state(driver):
    return driver.execute_script('return window.dragonView || null;')


def held(driver):
    """Hold the picture (the page's pause), so that the screenshot and the state agree."""
    driver.execute_script('window.dragonView.paused = true;')
    return view_state(driver)


def resume(driver):
    driver.execute_script('window.dragonView.paused = false;')


def canvas_rgb(driver, path):
    from PIL import Image
    from selenium.webdriver.common.by import By
    png = driver.find_element(By.ID, 'view').screenshot_as_png
    with open(path, 'wb') as stream:
        stream.write(png)
    return np.asarray(Image.open(io.BytesIO(png)).convert('RGB'))


def pixels_of(rgb, colour):
    return int(np.all(np.abs(rgb.astype(int) - colour) <= 8, axis=2).sum())


def colours_at_bench_centres(rgb, state, benches):
    """
    Return the colour around each of the core's bench centres at the page's time.

    The colour most of a 5 x 5 pixel patch has (a bench outline drawn across a centre blends
    a few pixels).
    """
    from dragon_kinematics.scenarios import coil_in
    positions = coil_in().state(np.array([state['t']])).positions[:, 0, :]
    tf = state['transform']
    out = []
    for k in benches:
        x, y = 0.5 * (positions[k] + positions[k + 1])
        px, py = int(round(tf['x0'] + x * tf['scale'])), int(round(tf['y0'] - y * tf['scale']))
        if 2 <= py < rgb.shape[0] - 2 and 2 <= px < rgb.shape[1] - 2:
            patch = [tuple(int(c) for c in p) for p in rgb[py - 2:py + 3, px - 2:px + 3]
                     .reshape(-1, 3)]
            out.append(max(set(patch), key=patch.count))
    return out


def close_to(colour, target):
    return all(abs(a - b) <= 8 for a, b in zip(colour, target))


def test_page_draws_the_dragon_live_in_chromium(processes, browser, tmp_path):
    viewer, _, page_url = start_viewer(processes)
    processes('dragon_collision', 'collision_node')
    browser.get(page_url)
    assert wait_for(lambda: view_state(browser) is not None, LIVENESS_S)
    assert view_state(browser)['live'] is False
    assert 'no data' in browser.find_element('id', 'status').text

    before = start_kinematics(processes, 100.0, 400.0)
    assert wait_for(lambda: (view_state(browser) or {}).get('frames', 0) >= 3, LIVENESS_S), \
        before.output() + viewer.output()
    state = held(browser)
    rgb = canvas_rgb(browser, tmp_path / 'before_limit.png')
    resume(browser)
    assert state['live'] and state['benches'] == 223 and 100.0 <= state['t'] <= 400.0
    assert browser.execute_script('return document.body.dataset.benches') == '223'
    seen = colours_at_bench_centres(rgb, state, range(1, 222))
    assert len(seen) > 200
    assert sum(close_to(c, BODY) for c in seen) >= 0.9 * len(seen), seen[:20]
    assert pixels_of(rgb, BODY) > 5000
    assert pixels_of(rgb, TOUCHING) == 0 and state['contacts'] == []

    before.interrupt()
    assert wait_for(lambda: view_state(browser)['live'] is False, LIVENESS_S), viewer.output()
    assert 'no data' in browser.find_element('id', 'status').text

    across = start_kinematics(processes, 410.0, 440.0)
    assert wait_for(lambda: view_state(browser)['live'] and view_state(browser)['red'] > 0
                    and view_state(browser)['t'] > LIMIT_S, LIVENESS_S), \
        across.output() + viewer.output()
    state = held(browser)
    rgb = canvas_rgb(browser, tmp_path / 'after_limit.png')
    browser.save_screenshot(str(tmp_path / 'after_limit_page.png'))
    shown_t = float(browser.find_element('id', 'time').text)
    assert abs(shown_t - state['t']) < 5.0   # the page's text and state tell the same time
    assert browser.find_element('id', 'clearance').text.endswith(' mm')
    assert float(browser.find_element('id', 'speed').text) == pytest.approx(1.0, abs=1e-3)
    assert state['benches'] == 223 and state['t'] > LIMIT_S
    touching = sorted({k for pair in state['contacts'] for k in pair})
    assert 0 in touching, state['contacts']
    assert pixels_of(rgb, TOUCHING) > 200
    red = colours_at_bench_centres(rgb, state, touching)
    assert red and all(close_to(c, TOUCHING) for c in red), (touching, red)
    resume(browser)
    assert wait_for(lambda: view_state(browser)['frames'] > state['frames'], LIVENESS_S)
    print('screenshots: %s' % ', '.join(sorted(os.listdir(tmp_path))))
    assert viewer.popen.poll() is None, viewer.output()
