#!/usr/bin/python3
"""The dashboard in a real browser: Debian's headless chromium (over its DevTools protocol) loads
the page from uvdosed running the default simulated station in fast virtual time on a June
morning, and the test checks that the UV index and a zone's dose shown on the page change as new
minutes arrive through /api/v1/events, that the maps, chart, labels and phone layout work, and
saves desktop and phone screenshots as artefacts.
usage: dashboard_browser_test.py UVDOSED ARTEFACT_DIR"""
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
import cdp_client  # noqa: E402
import web_harness  # noqa: E402

uvdosed, artefacts = sys.argv[1], sys.argv[2]
START = "2024-06-21T04:00:00Z"  # 06:00 in Payerne on a Friday: the UVI rises, workers go outdoors
SPEED = 600                     # one virtual minute every 0.1 s
SCREENSHOT_AFTER = 1718965800   # 2024-06-21T10:30Z, 12:30 local: half a day of curve, doses and alerts

# What the page shows, read in one round trip. The dashboard keeps counters of the minute events
# it handled in data-* attributes of <main> for exactly this purpose.
STATE_JS = r"""(() => {
  const main = document.querySelector('main');
  if (!main || !document.getElementById('uvi-value')) return {events: 0, minute: 0, zones: []};  // not loaded yet
  const card = document.getElementById('profile-construction_worker');
  const zones = card ? [...card.querySelectorAll('li[data-zone]')].map((li) => ({
      zone: li.dataset.zone, text: li.querySelector('.value').textContent,
      total: Number(li.dataset.totalJm2)})) : [];
  return {
    events: Number(main.dataset.minuteEvents || 0),
    minute: Number(main.dataset.lastMinute || 0),
    uviText: document.getElementById('uvi-value').textContent,
    uviLabel: document.getElementById('uvi-box').getAttribute('aria-label'),
    elevation: document.getElementById('sun-elevation').textContent,
    connection: document.getElementById('connection').textContent,
    zones,
  };
})()"""


def zone_text(state, zone):
    return next((z["text"] for z in state["zones"] if z["zone"] == zone), None)


def main():
    os.makedirs(artefacts, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="uvdose_browser_") as d:
        config = web_harness.write_default_station(d)
        daemon = web_harness.Daemon(uvdosed, config, START, SPEED)
        browser = None
        try:
            daemon.wait_for_minutes(2, timeout_s=300)
            browser = cdp_client.Browser(os.path.join(d, "chromium.log"))
            browser.call("Runtime.enable")
            browser.call("Page.enable")
            browser.set_viewport(1280, 900)
            browser.call("Page.navigate", url="http://127.0.0.1:%d/" % daemon.port)

            # The first minute event has been applied and the construction worker has zone rows.
            # A baseline once the construction worker is outdoors and one of his zones has a dose.
            first = browser.wait_for("(() => { const s = %s; return s.events >= 1 && s.zones.some((z) => z.total > 0)"
                                     " ? s : null; })()" % STATE_JS, 180, "a first minute event with a dose")
            # Follow the zone with the highest dose so far: it is in the sun and changes fastest.
            zone = max(first["zones"], key=lambda z: z["total"])["zone"]
            print("baseline: %d events, minute %d, UVI %s, %s = %s" % (
                first["events"], first["minute"], first["uviText"], zone, zone_text(first, zone)))
            assert first["uviText"] not in ("", "–"), first
            assert first["uviLabel"].startswith("UV index "), first["uviLabel"]
            assert first["elevation"].endswith("°"), first["elevation"]

            # Later minute events change the UVI text and that zone's dose text on the page. Each
            # change is recorded when first seen (they need not show in the same poll).
            changed = {}
            deadline = time.monotonic() + 240
            state = first
            while time.monotonic() < deadline and len(changed) < 2:
                state = browser.evaluate(STATE_JS)
                if state["events"] > first["events"] and state["minute"] > first["minute"]:
                    if "uvi" not in changed and state["uviText"] != first["uviText"]:
                        changed["uvi"] = state
                    if "dose" not in changed and zone_text(state, zone) != zone_text(first, zone):
                        changed["dose"] = state
                time.sleep(0.1)
            assert len(changed) == 2, "no change of %s: first %r, last %r" % ({"uvi", "dose"} - set(changed), first, state)
            for what, st in changed.items():
                print("%s changed after %d minute events (minute %d): UVI %s, %s = %s" % (
                    what, st["events"] - first["events"], st["minute"], st["uviText"], zone, zone_text(st, zone)))
            assert state["connection"].startswith("live"), state["connection"]
            # Within the day the dose only grows.
            before = next(z["total"] for z in first["zones"] if z["zone"] == zone)
            after = next(z["total"] for z in changed["dose"]["zones"] if z["zone"] == zone)
            assert after > before, (before, after)

            # Every profile card carries front and back maps that were shown for at least two
            # different minutes (a new picture follows each minute), and none failed to load.
            maps_js = r"""(() => [...document.querySelectorAll('.maps img')].map((i) => ({
                view: i.dataset.view, src: i.currentSrc, alt: i.alt, width: i.naturalWidth,
                loads: Number(i.dataset.loads || 0), errors: Number(i.dataset.errors || 0)})))()"""
            try:
                browser.wait_for("(() => { const m = %s; return m.length >= 10 && m.every((i) => i.loads >= 2 && "
                                 "i.width > 0); })()" % maps_js, 180, "every mannequin map to be shown twice")
            finally:
                print("maps: %r" % [(m["view"], m["loads"], m["errors"]) for m in browser.evaluate(maps_js)])
            maps = browser.evaluate(maps_js)
            assert {m["view"] for m in maps} == {"front", "back"}, maps
            assert all("&m=" in m["src"] and m["alt"] and m["errors"] == 0 for m in maps), maps
            profiles = browser.evaluate("document.querySelectorAll('section.profile').length")
            assert profiles == 5, profiles

            # Today's curve has points for the minutes so far; the WHO scale marks the current UVI.
            points = browser.evaluate("Number(document.getElementById('uv-chart').dataset.points || 0)")
            assert points >= 2, points
            marker = browser.evaluate("document.getElementById('uvi-scale').getAttribute('aria-valuenow')")
            assert marker is not None and float(marker) >= 0, marker

            # Screen readers: the bars are labelled meters, the live regions exist, images have text.
            a11y = browser.evaluate(r"""(() => ({
                meters: [...document.querySelectorAll('[role=meter]')].filter((m) =>
                    m.getAttribute('aria-label') && m.hasAttribute('aria-valuenow')).length,
                unlabelled: [...document.querySelectorAll('[role=meter]')].filter((m) => !m.getAttribute('aria-label')).length,
                live: document.querySelectorAll('[aria-live]').length,
                imgsWithoutAlt: [...document.querySelectorAll('img')].filter((i) => !i.alt).length,
                lang: document.documentElement.lang,
            }))()""")
            assert a11y["meters"] >= 5 and a11y["unlabelled"] == 0, a11y
            assert a11y["live"] >= 2 and a11y["imgsWithoutAlt"] == 0 and a11y["lang"] == "en", a11y

            # The screenshot shows the page after a morning of minutes arrived through the stream.
            browser.wait_for("Number(document.querySelector('main').dataset.lastMinute) >= %d" % SCREENSHOT_AFTER,
                             300, "the minute of the screenshot")
            browser.wait_for("(() => [...document.querySelectorAll('.maps img')].every((i) => i.naturalWidth > 0))()",
                             60, "the maps of the screenshot")
            quality = browser.evaluate("document.getElementById('quality').textContent")
            assert quality.startswith("measured"), quality
            browser.screenshot(os.path.join(artefacts, "dashboard.png"))

            # A phone: nothing wider than the screen, then a screenshot of the whole page.
            browser.set_viewport(390, 844, scale=2, mobile=True)
            overflow = browser.wait_for("""(() => { const w = document.documentElement.scrollWidth;
                return w <= 390 ? 'ok' : null; })()""", 30, "the page to fit a 390 px wide phone")
            assert overflow == "ok"
            # What a phone shows first (the full page would be a long strip).
            browser.screenshot(os.path.join(artefacts, "dashboard-phone.png"), full_page=False)

            errors = [e for e in browser.events if e["method"] == "Runtime.exceptionThrown"]
            assert not errors, errors[:3]
            print("screenshots in %s (dashboard.png, dashboard-phone.png)" % artefacts)
        finally:
            if browser:
                browser.close()
            rc = daemon.stop()
        assert rc == 0, "uvdosed exit %d:\n%s" % (rc, daemon.log_text()[-3000:])
    print("dashboard browser test: OK")


if __name__ == "__main__":
    main()
