"""End-to-end (issue 16, "Done when"): the thesis's shuttle mission
(examples/shuttle/mission.yaml) built from an EMPTY workspace in the studio
with its forms, palette and dialogs only -- the YAML pane is never typed in --
then run and read in the page.

The reference is the example itself: the file the studio wrote must pass
``lincov check`` and formulate the same problem as the example with the same
(shortened) end time: the same state vector, the same initial covariance,
the same measurement schedules and the same due and taken measurements
(engine.schedule.MeasurementPlan on both Problems).
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

import lincov
from lincov.engine.expressions import Compiler
from lincov.engine.nominal import Nominal
from lincov.engine.schedule import MeasurementPlan

from test_browser import RECORD_PROGRESS, check_errors, open_page, yaml_has  # tests/studio/test_browser.py

SHUTTLE = Path(__file__).resolve().parents[2] / "examples" / "shuttle"

ORBITERS = {  # examples/shuttle/mission.yaml
    "tdrss_1": {"a": "42164 km", "e": "0", "i": "0 deg", "raan": "0 deg", "argp": "0 deg", "nu": "-41 deg"},
    "tdrss_2": {"a": "42164 km", "e": "0", "i": "0 deg", "raan": "0 deg", "argp": "0 deg", "nu": "-171 deg"},
    "tdrss_4": {"a": "42164 km", "e": "0", "i": "0 deg", "raan": "0 deg", "argp": "0 deg", "nu": "-62 deg"},
    "gps_1": {"a": "26560 km", "e": "0", "i": "55 deg", "raan": "200 deg", "argp": "0 deg", "nu": "25 deg"},
    "gps_4": {"a": "26560 km", "e": "0", "i": "55 deg", "raan": "125 deg", "argp": "0 deg", "nu": "107 deg"},
    "gps_11": {"a": "26560 km", "e": "0", "i": "55 deg", "raan": "240 deg", "argp": "0 deg", "nu": "73 deg"},
}
SIGMAS = [("atlantis.r", "100 m"), ("atlantis.v", "0.1 m/s"), ("beacon_1.r", "10 m")] + [
    (f"{p}.{q}", s) for p in ("tdrss_1", "tdrss_2", "tdrss_4") for q, s in (("r", "75 m"), ("v", "0.01 m/s"))] + [
    (f"{p}.{q}", s) for p in ("gps_1", "gps_4", "gps_11") for q, s in (("r", "5 m"), ("v", "1 mm/s"))]
END = "6 min"  # shortened from 20 min for the test's time; the off period (4.0 to 5.2 min) is inside


def due_and_taken(problem):
    """[(boundary, measurement name, taken), ...] of a Problem's whole run."""
    times = problem.simulation.times()
    nominal = Nominal(problem, times)
    plan = MeasurementPlan(problem, times, Compiler(problem))
    events = plan.chunk(0, len(times) - 1, lambda a, b: nominal.signals("boundary", a, b))
    return [(k, problem.measurements[ev.meas].name, ev.taken) for k in sorted(events) for ev in events[k]]


def test_build_the_shuttle_mission_from_an_empty_workspace(tmp_path, serve, browser):
    work = tmp_path / "mine"
    work.mkdir()
    shutil.copyfile(SHUTTLE / "atlantis.csv", work / "atlantis.csv")  # the user's trajectory table
    mission = work / "mission.yaml"
    server = serve(mission)
    page, errors = open_page(browser, server.url)
    typed_in_yaml = []
    page.expose_function("__typedInYaml", lambda: typed_in_yaml.append(1))
    page.evaluate("document.getElementById('yaml').addEventListener('input', e => { if (e.isTrusted) window.__typedInYaml(); })")

    page.click("#templates button[data-template='empty']")
    page.wait_for_selector("#diagnostics li:has-text('add a platform')")

    def settle():
        page.wait_for_function("!document.querySelector('#status').textContent.startsWith('saving')")

    def fill(path, value, expect=None):
        page.locator(f"[name='{path}']").fill(value)
        yaml_has(page, expect if expect is not None else f"{path.split('/')[-1]}: {value}")

    def choose(path, value):
        page.select_option(f"select[name='{path}']", value)
        yaml_has(page, f"{path.split('/')[-1]}: {value}")

    def unfold(path):
        page.click(f"details[data-path='{path}'] > summary")

    # Earth as in the example (thesis 3.1 "Body: Earth"), replacing the template's catalog copy
    page.click("#tree li[data-path='bodies/earth']")
    fill("bodies/earth/mu", "3.986e14 m^3/s^2")
    fill("bodies/earth/radius", "6378 km")
    fill("bodies/earth/atmosphere_height", "25 km")
    fill("bodies/earth/rotation", "[0, 0, 7.292115e-5] rad/s", expect="7.292115e-5] rad/s")
    choose("bodies/earth/gravity", "point_mass")
    page.locator("[name='bodies/earth/use']").fill("")
    page.wait_for_function("!document.getElementById('yaml').value.includes('use: earth')")

    def new_platform(name, kind):
        page.click("#tree button[data-add='platforms']")
        page.fill("#new-name", name)
        page.select_option("#new-type", kind)
        page.click("#dialog-ok")
        page.wait_for_selector(f"#form-title:text-is('platforms › {name}')")

    new_platform("atlantis", "vehicle")
    fill("platforms/atlantis/central_body", "earth")
    unfold("platforms/atlantis/trajectory")
    # the file field offers the tables beside the mission
    page.wait_for_function("[...document.querySelectorAll('#data-files option')].map(o => o.value).join() === 'atlantis.csv'")
    assert page.get_attribute("[name='platforms/atlantis/trajectory/file']", "list") == "data-files"
    fill("platforms/atlantis/trajectory/file", "atlantis.csv")
    fill("platforms/atlantis/trajectory/columns", "t, x, y, z, vx, vy, vz, ax, ay, az",
         expect="columns: [t, x, y, z, vx, vy, vz, ax, ay, az]")
    choose("platforms/atlantis/trajectory/frame", "inertial")
    unfold("platforms/atlantis/process_noise")
    fill("platforms/atlantis/process_noise/velocity", "1e-10 m^2/s^3")

    new_platform("beacon_1", "beacon")
    for key, value in [("body", "earth"), ("latitude", "41.75 deg"), ("longitude", "-125.12 deg"),
                       ("altitude", "1.342 km"), ("elevation_mask", "8 deg")]:
        fill(f"platforms/beacon_1/{key}", value)

    for name, elements in ORBITERS.items():
        new_platform(name, "orbiter")
        fill(f"platforms/{name}/central_body", "earth")
        unfold(f"platforms/{name}/elements")
        for key, value in elements.items():
            page.locator(f"[name='platforms/{name}/elements/{key}']").fill(value)
        yaml_has(page, f"nu: {elements['nu']}")
        settle()

    # the sensors, from the palette: the IMU dragged onto atlantis, the radio with its + button
    page.drag_and_drop("#palette li[data-sensor='imu']", "#tree li[data-path='platforms/atlantis']")
    page.wait_for_selector("#dialog[open]")
    assert page.input_value("#m-platform") == "atlantis"
    page.fill("#m-name", "imu")
    page.select_option("#m-implementation", "litton_a190")
    page.click("#dialog-ok")
    yaml_has(page, "imu: {sensor: imu, implementation: litton_a190}")

    def add_radio(host, modelled, consider=()):
        page.click("#palette li[data-sensor='two_way_range'] button.add")
        page.wait_for_selector("#dialog[open]")
        page.select_option("#m-platform", host)
        page.fill("#m-name", "radio")
        if host == "atlantis":
            page.select_option("#m-implementation", "litton_cc121")
        for box in page.locator("#m-model input").all():
            box.set_checked(box.get_attribute("value") in modelled)
        for term in consider:
            page.check(f"#m-consider input[value='{term}']")
        page.click("#dialog-ok")
        page.wait_for_selector(f"fieldset[data-path='platforms/{host}/sensors/radio']")

    add_radio("atlantis", {"clock_bias", "delay_bias", "clock_drift"}, consider=["clock_drift"])
    yaml_has(page, "consider: [clock_drift]")
    for far in ["beacon_1", *ORBITERS]:
        add_radio(far, set())
    yaml_has(page, "include: [lib:sensors/imu, lib:sensors/two_way_range]")

    # the measurement: the radio's other ends are offered (the platforms with the same sensor)
    page.click("#tree button[data-add='measurements']")
    page.select_option("#new-sensor", "atlantis.radio")
    assert page.input_value("#new-assoc input[data-assoc='other']") == "beacon_1, " + ", ".join(ORBITERS)
    page.fill("#new-frequency", "5 Hz")
    page.click("#dialog-ok")
    yaml_has(page, "sensor: atlantis.radio")
    # its off period, in the structured editor: rows of start and end with units
    page.click("#tree li[data-path='measurements/0']")
    page.click("button.add-off[data-path='measurements/0/off/+']")
    page.wait_for_selector(".off-row[data-index='0']")
    assert page.input_value("select[name='measurements/0/off/0/0/unit']") == "min"
    page.fill("input[name='measurements/0/off/0/0']", "4.0")
    page.fill("input[name='measurements/0/off/0/1']", "5.2")
    yaml_has(page, "off: [[4.0 min, 5.2 min]]")

    page.click("#tree li[data-path='simulation']")
    fill("simulation/start", "0 s")
    fill("simulation/end", END)
    fill("simulation/step", "0.2 s")
    choose("simulation/integrator", "rk4")
    choose("simulation/update", "auto")
    unfold("simulation/output")
    fill("simulation/output/every", "1 s")
    fill("simulation/output/covariance", "0 s, 4 min, 5.2 min, end", expect="covariance: [0 s, 4 min, 5.2 min, end]")

    page.click("#tree li[data-path='initial_covariance']")
    for path, sigma in SIGMAS:
        page.click("button.add-entry[data-path='initial_covariance/+']")
        page.fill("#new-entry", path)
        page.fill("#new-entry-value", sigma)
        page.click("#dialog-ok")
        yaml_has(page, f"{path}: {sigma}")

    # an output plot, from the + of Outputs and its form
    page.click("#tree button[data-add='outputs']")
    page.select_option("#new-output-kind", "plot")
    page.fill("#new-y", "3 * sigma(atlantis.r, frame=ric(atlantis))")
    page.fill("#new-title", "Atlantis position error, 3-sigma, RIC")
    page.click("#dialog-ok")
    page.wait_for_selector("#form-title:text-is('outputs › 0')")
    assert page.locator(".field[data-path='outputs/0/plot/y'] .syntax.ok").inner_text().startswith("parses: 3 * sigma(")
    fill("outputs/0/plot/x_label", "time (min)")
    fill("outputs/0/plot/y_label", "3-sigma (m)")
    fill("outputs/0/plot/file", "atlantis_position.png")
    settle()
    page.wait_for_selector("#diagnostics li.ok")
    assert page.locator("#diagnostics li").all_inner_texts() == ["lincov check: no problems"], mission.read_text()
    assert check_errors(mission) == []

    # the workspace shows the nominal trajectories before any run, links coloured at the slider's time
    page.click(".tabs button[data-tab='workspace']")
    page.wait_for_selector("#scene[data-view='preview'] polyline")
    assert page.locator("#scene g.platform").count() == 8
    for t, some_taken in ((100, True), (270, False)):  # 270 s is inside the off period
        page.eval_on_selector("#time", f"e => {{ e.value = {t}; e.dispatchEvent(new Event('input')); }}")
        page.wait_for_selector(f"#time-label:has-text('t = {t}.0 s')", timeout=120_000)
        assert page.locator("#scene line.link").count() == 7
        assert (page.locator("#scene line.link.taken").count() > 0) == some_taken

    # the same problem as the example, with the same end
    reference = tmp_path / "reference"
    reference.mkdir()
    shutil.copyfile(SHUTTLE / "atlantis.csv", reference / "atlantis.csv")
    text = (SHUTTLE / "mission.yaml").read_text()
    assert "  end: 20 min\n" in text
    (reference / "mission.yaml").write_text(text.replace("  end: 20 min\n", f"  end: {END}\n"))
    mine, ref = lincov.formulate(lincov.load(mission)), lincov.formulate(lincov.load(reference / "mission.yaml"))
    assert [s.path for s in mine.states] == [s.path for s in ref.states]
    assert mine.consider.tolist() == ref.consider.tolist()
    np.testing.assert_allclose(mine.P0, ref.P0, rtol=1e-12, atol=0)
    assert mine.schedules == ref.schedules
    assert [(m.name, m.sensor, m.target, m.schedule) for m in mine.measurements] == \
        [(m.name, m.sensor, m.target, m.schedule) for m in ref.measurements]
    np.testing.assert_array_equal(mine.simulation.times(), ref.simulation.times())
    plan = due_and_taken(mine)
    assert plan == due_and_taken(ref)
    assert any(taken for *_, taken in plan) and not all(taken for *_, taken in plan)

    # run it and read the results
    page.evaluate(RECORD_PROGRESS)
    page.click("#run")
    page.wait_for_selector("#run-state:has-text('done 100%')", timeout=300_000)
    page.wait_for_selector("#results[data-shown]")  # plot, timeline, covariance and scene drawn
    shown = page.evaluate("window.__progress")
    assert shown[-1] == "100" and any(0 < int(v) < 100 for v in shown), shown
    assert page.locator("#plot path.curve").count() == 3  # the output's RIC components
    assert page.locator("#plot-presets button").all_inner_texts() == ["Atlantis position error, 3-sigma, RIC"]
    rows = page.locator("#timeline text").all_text_contents()
    assert "atlantis.radio → beacon_1" in rows and "atlantis.radio → gps_11" in rows
    assert page.locator("#timeline rect.gated").count() > 0 and page.locator("#timeline rect.taken").count() > 0
    assert page.locator("#cov-at option").all_inner_texts() == ["0 s", "240 s", "312 s", "360 s"]
    assert not errors and not typed_in_yaml
