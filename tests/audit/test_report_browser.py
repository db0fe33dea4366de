"""report.html in a real browser: Debian's chromium, headless, driven through chromedriver. One row
per asset, the severity filter hides what it should, every thumbnail loads, sorting works, a row
opens its findings, and the console stays clean. The page is opened from the folder (file://):
it must work offline."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import viewer
from tests.audit.defects import DEFECTS, chain, write_defects

ODD = "<!--<script>odd & 'name'.glb"
ASSETS = len(DEFECTS) + 2  # the defects, broken.glb and ODD

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    webdriver = pytest.importorskip("selenium.webdriver")
    if not (CHROMIUM and DRIVER):
        pytest.skip("chromium and chromedriver are not installed (make system-deps installs them)")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", "--window-size=1400,1000",
                 f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    from selenium.webdriver.chrome.service import Service

    driver = webdriver.Chrome(options=options, service=Service(executable_path=DRIVER))
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("lib")
    write_defects(folder)
    (folder / "broken.glb").write_bytes(b"not a model")
    chain(names=["a", "b", "c", "d"]).save_glb(folder / ODD)  # a name that could end the page's script
    out = tmp_path_factory.mktemp("report")
    report = viewer.audit([str(folder)], out=out, jobs=2, thumbnails="clips")
    return out / "report.html", report


def _rows(driver):
    return driver.find_elements("css selector", "#rows tr.asset")


def test_the_page_shows_every_asset_and_filters(browser, page):
    from selenium.webdriver.support.ui import Select

    html, report = page
    browser.get(html.as_uri())
    assert len(_rows(browser)) == len(report.assets) == ASSETS
    assert any(ODD in r.text for r in _rows(browser))
    severity = Select(browser.find_element("id", "severity"))
    severity.select_by_value("error")
    shown = {r.get_attribute("data-worst") for r in _rows(browser)}
    errors = [a for a in report.assets if a.worst == "error"]
    assert shown == {"error"} and len(_rows(browser)) == len(errors) == 2  # broken.glb and collapsed_root.glb
    severity.select_by_value("clean")
    assert len(_rows(browser)) == sum(a.worst is None for a in report.assets)
    severity.select_by_value("all")
    Select(browser.find_element("id", "code")).select_by_value("skin.palette")
    (row,) = _rows(browser)
    assert "palette300.glb" in row.text
    Select(browser.find_element("id", "code")).select_by_value("")
    assert len(_rows(browser)) == ASSETS


def test_every_thumbnail_loads_and_a_row_opens_its_findings(browser, page):
    html, report = page
    browser.get(html.as_uri())
    images = browser.find_elements("css selector", "#rows img")
    assert len(images) == sum(1 for a in report.assets if a.thumbnails.get("still")) == ASSETS - 1
    loaded = browser.execute_script(
        "return [...document.images].every(i => i.complete && i.naturalWidth === 192)")
    assert loaded
    row = next(r for r in _rows(browser) if "huge_texture.glb" in r.text)
    row.click()
    details = browser.find_element("css selector", "tr.details")
    assert "material.texture-size" in details.text and "4100x4" in details.text
    strips = browser.execute_script(
        "return [...document.querySelectorAll('tr.details .strips img')].map(i => i.complete && i.naturalWidth)")
    assert strips == [128]  # the clip's animated strip


def test_sorting_by_a_column(browser, page):
    html, _ = page
    browser.get(html.as_uri())
    header = browser.find_element("css selector", "th[data-key='joints']")
    header.click()
    joints = [r.find_elements("css selector", "td")[8].text.replace(",", "") for r in _rows(browser)]
    values = [int(j) for j in joints if j]
    assert values == sorted(values) and values[-1] == 300
    header.click()
    first = _rows(browser)[0].find_elements("css selector", "td")[8].text.replace(",", "")
    assert first == "300"


def test_the_console_has_no_errors(browser, page):
    html, _ = page
    browser.get(html.as_uri())
    _rows(browser)[0].click()
    logs = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
    assert logs == [], logs


def test_the_page_needs_no_network(page):
    html, _ = page
    text = Path(html).read_text()
    assert "http://" not in text.replace("http://www.w3.org", "") and "https://" not in text


def test_a_large_library_is_shown_in_pages(browser, tmp_path):
    """450 assets (records made here, no audit run): 200 rows a page, the pages reach them all."""
    from viewer.audit.records import AssetRecord, Report
    from viewer.audit.run import write_report

    assets = [AssetRecord(path=f"lib/char{k:03d}.glb", format="glb", figures={"vertices": k}) for k in range(450)]
    write_report(Report(assets=assets), tmp_path)
    browser.get((tmp_path / "report.html").as_uri())
    assert len(_rows(browser)) == 200
    assert "450 of 450 shown (page 1 of 3)" in browser.find_element("id", "shown").text
    buttons = browser.find_elements("css selector", "#pages button")
    assert [b.text for b in buttons] == ["1-200", "201-400", "401-450"]
    buttons[2].click()
    rows = _rows(browser)
    assert len(rows) == 50 and "char449.glb" in rows[-1].text
    browser.find_element("id", "search").send_keys("char44")
    assert len(_rows(browser)) == 10 and not browser.find_elements("css selector", "#pages button")
