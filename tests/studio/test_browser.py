"""End-to-end: the studio's real page in headless Chromium (Playwright, with
Debian's /usr/bin/chromium), against a real server on 127.0.0.1.

* the example: add a sensor from the palette, change a frequency, see the
  `lincov check` diagnostic appear beside the field and go when fixed, run,
  watch the progress bar, read the plot, the timeline and the covariance, and
  find the file on disk changed as expected with its comments intact;
* a second tab (and a text editor) on the same file sees the changes;
* a mission built from an empty workspace without writing YAML, run and read.
"""
from __future__ import annotations

import re

from click.testing import CliRunner

import lincov
from lincov.cli import lincov as cli

# the page keeps the values its progress bar showed, to prove the progress was streamed
RECORD_PROGRESS = """
window.__progress = [];
new MutationObserver(() => {
  const v = document.getElementById('progress-bar').getAttribute('aria-valuenow');
  if (window.__progress[window.__progress.length - 1] !== v) window.__progress.push(v);
}).observe(document.getElementById('progress-bar'), {attributes: true});
"""


def open_page(browser, url):
    page = browser.new_page(viewport={"width": 1500, "height": 950})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']")
    return page, errors


def yaml_has(page, text):
    page.wait_for_function("t => document.getElementById('yaml').value.includes(t)", arg=text)


def check_errors(path) -> list[str]:
    res = CliRunner().invoke(cli, ["check", str(path)])
    return [line for line in res.stderr.splitlines() if ": error: " in line]


def run_and_wait(page):
    page.evaluate(RECORD_PROGRESS)
    page.click("#run")
    page.wait_for_selector("#run-state:has-text('done 100%')", timeout=180_000)
    # the plot, the timeline, the covariance and the scene are drawn one request each after the
    # run ends: read them only once the page says all are shown
    page.wait_for_selector("#results[data-shown]")
    assert page.locator("#plot path.curve").count() > 0
    return page.evaluate("window.__progress")


def test_edit_the_example_run_it_and_read_the_results(shuttle, serve, browser, tmp_path):
    before = shuttle.read_text()
    server = serve(shuttle)
    page, errors = open_page(browser, server.url)
    assert page.locator("#diagnostics li.ok").inner_text() == "lincov check: no problems"
    assert page.input_value("#yaml") == before
    page.screenshot(path=str(tmp_path / "workspace.png"))

    # a shorter run: the simulation form
    page.click("#tree li[data-path='simulation']")
    page.fill("input[name='simulation/end']", "6 min")
    yaml_has(page, "  end: 6 min\n")

    # the palette: drop the position fix on atlantis; the manifestation dialog
    page.click(".tabs button[data-tab='workspace']")
    page.drag_and_drop("#palette li[data-sensor='position_fix_x']", "#tree li[data-path='platforms/atlantis']")
    page.wait_for_selector("#dialog[open]")
    assert page.input_value("#m-platform") == "atlantis"
    assert page.input_value("#m-name") == "position_fix_x"
    assert page.locator("#m-implementation option").all_inner_texts() == ["(default: generic_gps_fix)", "generic_gps_fix"]
    assert page.locator("#m-model input").count() == 1 and page.locator("#m-model input").is_checked()
    page.fill("#m-name", "gps_x")
    page.select_option("#m-implementation", "generic_gps_fix")
    page.screenshot(path=str(tmp_path / "palette.png"))
    page.click("#dialog-ok")
    yaml_has(page, "gps_x: {sensor: position_fix_x, implementation: generic_gps_fix}")
    yaml_has(page, "lib:sensors/position_fix]")
    assert page.locator("#form-title").inner_text() == "platforms › atlantis"
    assert page.locator("fieldset[data-path='platforms/atlantis/sensors/gps_x']").count() == 1

    # a measurement of the new sensor, from the + of Measurements
    page.click("#tree button[data-add='measurements']")
    page.select_option("#new-sensor", "atlantis.gps_x")
    page.fill("#new-frequency", "0.5 Hz")
    page.click("#dialog-ok")
    yaml_has(page, "  - {sensor: atlantis.gps_x, frequency: 0.5 Hz}")

    # change a frequency: a bad value shows the diagnostic of `lincov check` beside the field, a good one clears it
    page.click("#tree li[data-path='measurements/0']")
    freq = "input[name='measurements/0/frequency']"
    assert page.input_value(freq) == "5 Hz"
    page.fill(freq, "5 Hzz")
    diag = page.locator(".field[data-path='measurements/0/frequency'] .diag")
    diag.wait_for()
    (expected,) = check_errors(shuttle)  # the bad value is on disk, as in a text editor
    assert diag.inner_text() == expected
    assert re.match(rf"{re.escape(str(shuttle))}:\d+:\d+: error: frequency", expected)
    assert page.locator("#diagnostics li").all_inner_texts() == [expected]
    assert "bad" in page.get_attribute("#tree li[data-path='measurements/0']", "class")
    page.screenshot(path=str(tmp_path / "diagnostic.png"))
    page.fill(freq, "1 Hz")
    diag.wait_for(state="detached")
    page.wait_for_selector("#diagnostics li.ok")
    assert check_errors(shuttle) == []

    # run, with the progress streamed into the bar
    shown = run_and_wait(page)
    assert shown[-1] == "100" and any(0 < int(v) < 100 for v in shown), shown
    assert page.locator("#plot path.curve").count() == 3  # the first output: RIC components
    assert page.locator("#plot-presets button").count() == 4
    page.screenshot(path=str(tmp_path / "results.png"), full_page=True)
    # several curves, log scale
    page.fill("#plot-y", "3 * sigma(atlantis.r, frame=ric(atlantis))\nc * sigma(atlantis.radio.clock_bias)\nsigma(atlantis.gps_x.bias)")
    page.check("#plot-log")
    page.click("#plot-go")
    page.wait_for_function("document.querySelectorAll('#plot path.curve').length === 5")
    assert page.locator("#plot-error").inner_text() == ""
    page.fill("#plot-y", "sigma(atlantis.q)")
    page.click("#plot-go")
    page.wait_for_selector("#plot-error:has-text('atlantis.q')")
    # the measurement timeline: the radio rows and the new sensor's, taken (green) and gated or off
    rows = page.locator("#timeline text").all_text_contents()
    assert "atlantis.gps_x → -" in rows and "atlantis.radio → beacon_1" in rows
    assert page.locator("#timeline rect.taken").count() > 0 and page.locator("#timeline rect.gated").count() > 0
    page.select_option("#cov-at", "240")
    page.fill("#cov-rows", "atlantis.r")
    page.press("#cov-rows", "Enter")
    page.wait_for_selector("#covariance th:has-text('atlantis.r[2]')")
    # the workspace: links at a chosen time
    page.click(".tabs button[data-tab='workspace']")
    page.eval_on_selector("#time", "e => { e.value = 100; e.dispatchEvent(new Event('input')); }")
    page.wait_for_selector("#time-label:has-text('t = 100.0 s')")
    assert page.locator("#scene line.link.taken").count() > 0
    assert page.locator("#scene g.platform").count() == 8
    assert page.get_attribute("#dl-nc", "href").endswith("/download/nc")
    assert not errors

    # the file on disk: the edits, and every comment of the example
    after = shuttle.read_text()
    comments = [line.split("#", 1)[1] for line in before.splitlines() if "#" in line]
    assert all(c in after for c in comments)
    assert "include: [lib:sensors/imu, lib:sensors/two_way_range, lib:sensors/position_fix]\n" in after
    assert "    frequency: 1 Hz\n" in after and "  end: 6 min\n" in after
    assert "      gps_x: {sensor: position_fix_x, implementation: generic_gps_fix}\n" in after
    assert after.index("gps_x: {sensor") < after.index("  # The far ends carry the same radio")
    mission = lincov.load(shuttle)
    assert mission.platforms["atlantis"].sensors["gps_x"].implementation == "generic_gps_fix"
    assert mission.measurements[0].frequency == 1.0 and mission.simulation.end == 360.0
    import difflib

    diff = [d for d in difflib.ndiff(before.splitlines(), after.splitlines()) if d[:2] in ("- ", "+ ")]
    assert [d for d in diff if d.startswith("- ")] == [
        "- include: [lib:sensors/imu, lib:sensors/two_way_range]",
        "-     frequency: 5 Hz",
        "-   end: 20 min",
    ]
    assert len(diff) == 3 + 5  # three lines changed, two added: the new sensor and its measurement


def test_a_second_tab_and_a_text_editor_see_the_changes(shuttle, serve, browser):
    server = serve(shuttle)
    one, errors1 = open_page(browser, server.url)
    two, errors2 = open_page(browser, server.url)
    one.click("#tree li[data-path='mission']")
    one.fill("input[name='name']", "Shuttle, edited in tab one")
    yaml_has(two, "name: Shuttle, edited in tab one\n")
    two.click("#tree li[data-path='mission']")
    assert two.input_value("input[name='name']") == "Shuttle, edited in tab one"
    # the YAML pane of tab two, then a text editor: tab one follows
    two.fill("#yaml", two.input_value("#yaml").replace("step: 0.2 s", "step: 0.5 s"))
    yaml_has(one, "step: 0.5 s  ")
    shuttle.write_text(shuttle.read_text().replace("end: 20 min", "end: 15 min"))
    yaml_has(one, "end: 15 min")
    yaml_has(two, "end: 15 min")
    assert "step: 0.5 s" in shuttle.read_text() and not errors1 and not errors2
    # a run started and cancelled from the page
    one.click("#run")
    one.wait_for_selector("#cancel:enabled")
    one.click("#cancel")
    one.wait_for_selector("#run-state:has-text('cancelled')", timeout=120_000)
    assert one.is_enabled("#run") and one.is_disabled("#cancel")
    assert one.locator("#results").is_hidden()


def test_build_a_mission_from_an_empty_workspace(tmp_path, serve, browser):
    """No YAML written: a template, then dialogs and forms only (an orbiter
    ranging to a beacon with the thesis radio), run and read."""
    mission = tmp_path / "new" / "mission.yaml"
    mission.parent.mkdir()
    server = serve(mission)
    page, errors = open_page(browser, server.url)
    page.click("#templates button[data-template='empty']")
    page.wait_for_selector("#diagnostics li:has-text('add a platform')")
    page.click("#tree li[data-path='bodies/earth']")  # the catalog's values, as the placeholders of the body's form
    assert page.get_attribute("input[name='bodies/earth/mu']", "placeholder").startswith("default: 3.986")

    def new_platform(name, kind):
        page.click("#tree button[data-add='platforms']")
        page.fill("#new-name", name)
        page.select_option("#new-type", kind)
        page.click("#dialog-ok")
        page.wait_for_selector(f"#form-title:has-text('platforms › {name}')")

    def fill(path, value):
        field = page.locator(f"input[name='{path}']")
        field.fill(value)
        yaml_has(page, f"{path.split('/')[-1]}: {value}")

    new_platform("sat", "orbiter")
    fill("platforms/sat/central_body", "earth")
    page.click("details[data-path='platforms/sat/elements'] > summary")
    for key, value in [("a", "6778 km"), ("e", "0.001"), ("i", "51.6 deg"), ("raan", "10 deg"), ("argp", "0 deg"), ("nu", "5 deg")]:
        fill(f"platforms/sat/elements/{key}", value)
    new_platform("site", "beacon")
    fill("platforms/site/body", "earth")
    fill("platforms/site/latitude", "20 deg")
    fill("platforms/site/longitude", "10 deg")
    fill("platforms/site/elevation_mask", "5 deg")

    for host, model in [("sat", None), ("site", [])]:
        page.click("#palette li[data-sensor='two_way_range'] button")
        page.select_option("#m-platform", host)
        page.select_option("#m-implementation", "litton_cc121")
        if model == []:
            for box in page.locator("#m-model input").all():
                box.uncheck()
        page.click("#dialog-ok")
        yaml_has(page, f"{host}:")
        page.wait_for_selector(f"fieldset[data-path='platforms/{host}/sensors/two_way_range']")

    page.click("#tree button[data-add='measurements']")
    page.select_option("#new-sensor", "sat.two_way_range")
    assert page.input_value("#new-assoc input[data-assoc='other']") == "site"
    page.fill("#new-frequency", "1 Hz")
    page.click("#dialog-ok")
    yaml_has(page, "sensor: sat.two_way_range")

    page.click("#tree li[data-path='simulation']")  # a list field takes "a, b, c"
    page.click("details[data-path='simulation/output'] > summary")
    page.fill("input[name='simulation/output/covariance']", "0 s, 5 min, end")
    yaml_has(page, "    covariance: [0 s, 5 min, end]\n")

    page.click("#tree li[data-path='initial_covariance']")
    for path, sigma in [("sat.r", "100 m"), ("sat.v", "0.1 m/s"), ("site.r", "10 m")]:
        page.click("button.add-entry[data-path='initial_covariance/+']")
        page.fill("#new-entry", path)
        page.fill("#new-entry-value", sigma)
        page.click("#dialog-ok")
        yaml_has(page, f"{path}: {sigma}")
    page.wait_for_function("!document.querySelector('#status').textContent.startsWith('saving')")
    assert page.locator("#diagnostics li").all_inner_texts() == ["lincov check: no problems"], mission.read_text()
    assert check_errors(mission) == []

    run_and_wait(page)
    page.fill("#plot-y", "3 * sigma(sat.r)")
    page.click("#plot-go")
    page.wait_for_function("document.querySelectorAll('#plot path.curve').length === 3")
    assert "sat.two_way_range → site" in page.locator("#timeline text").all_text_contents()
    assert page.locator("#cov-at option").all_inner_texts() == ["0 s", "300 s", "600 s"]
    page.click("#budget-go")
    page.wait_for_selector("#budget th:has-text('total 1-sigma (RSS)')", timeout=120_000)
    assert page.locator("#budget tr").first.locator("th").all_inner_texts()[:2] == ["source", "sat.r (% of variance)"]
    assert not errors
    m = lincov.load(mission)
    assert set(m.platforms) == {"sat", "site"} and m.measurements[0].frequency == 1.0
    assert m.platforms["site"].sensors["two_way_range"].model == ()
