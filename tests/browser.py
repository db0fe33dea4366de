"""Headless Chromium (Debian's chromium through chromedriver) for the tests that open pages: the audit's
report and the notebook widget's saved page. WebGL2 runs on SwiftShader (software), so no GPU is needed."""

from __future__ import annotations

import shutil

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
FLAGS = ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--window-size=1400,1000",
         "--force-device-scale-factor=1")
WEBGL_FLAGS = ("--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist")


def chromium(profile, webgl: bool = False):
    """A selenium Chrome driver, headless; skips the test when selenium, chromium or chromedriver is missing.
    ``webgl``: software WebGL through SwiftShader (else the GPU process is off)."""
    webdriver = pytest.importorskip("selenium.webdriver")
    if not (CHROMIUM and DRIVER):
        pytest.skip("chromium and chromedriver are not installed (make system-deps installs them)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS + (WEBGL_FLAGS if webgl else ("--disable-gpu",)) + (f"--user-data-dir={profile}",):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(options=options, service=Service(executable_path=DRIVER))


def console_errors(driver) -> list[str]:
    """The SEVERE entries of the page's console since the last call."""
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]
