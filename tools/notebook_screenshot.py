"""The README's screenshot of the widget in JupyterLab: docs/notebook_example.ipynb run in a headless
JupyterLab on 127.0.0.1, opened in headless Chromium (software WebGL), captured to docs/images/.

    python tools/notebook_screenshot.py --jupyter /tmp/jlab/bin/jupyter [--out docs/images/notebook_jupyterlab.jpg]

``--jupyter``: a JupyterLab with anywidget's lab extension (a scratch venv: ``pip install jupyterlab
anywidget``), whose kernel "viewer" runs this project's venv (``.venv/bin/python -m ipykernel install
--prefix SCRATCH --name viewer``). Not part of the tests.
"""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
PORT = 8899
# no file browser, no news toast; the first code cell (and its widget) at the top of the view
TIDY = """
window.jupyterapp.shell.collapseLeft();
for (const b of document.querySelectorAll('.jp-toast-button')) if (b.textContent.trim() === 'No') b.click();
document.querySelectorAll('.jp-CodeCell')[0].scrollIntoView();
"""


def start_lab(jupyter: str, folder: Path) -> subprocess.Popen:
    nb = json.loads((ROOT / "docs" / "notebook_example.ipynb").read_text())
    nb["metadata"]["kernelspec"] = {"name": "viewer", "display_name": "viewer (.venv)", "language": "python"}
    (folder / "notebook_example.ipynb").write_text(json.dumps(nb))
    return subprocess.Popen([jupyter, "lab", "--no-browser", "--ip=127.0.0.1", f"--port={PORT}",
                             "--IdentityProvider.token=", "--ServerApp.password=", "--allow-root",
                             "--LabApp.expose_app_in_browser=True",
                             f"--ServerApp.root_dir={folder}"], stdout=subprocess.DEVNULL,
                            stderr=(folder / "lab.log").open("w"))


def wait_port(timeout: float = 90.0) -> None:
    import socket

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", PORT)) == 0:
                return
        time.sleep(0.5)
    raise TimeoutError(f"JupyterLab did not listen on port {PORT}")


def wait_for(driver, script: str, timeout: float = 120.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.5)
    raise TimeoutError(script)


def capture(out: Path, jupyter: str) -> None:
    from tests.browser import chromium

    with tempfile.TemporaryDirectory() as folder:
        lab = start_lab(jupyter, Path(folder))
        driver = chromium(Path(folder) / "profile", webgl=True)
        try:
            driver.set_window_size(1200, 1000)
            wait_port()
            driver.get(f"http://127.0.0.1:{PORT}/lab/tree/notebook_example.ipynb")
            wait_for(driver, "return window.jupyterapp && document.querySelector('.jp-Notebook')")
            time.sleep(4)  # the kernel starts
            driver.execute_script("window.jupyterapp.commands.execute('notebook:run-all-cells')")
            wait_for(driver, "return document.querySelectorAll('.viewer-canvas').length >= 2")
            time.sleep(6)  # the clip plays a while
            driver.execute_script(TIDY)
            time.sleep(1)
            png = driver.get_screenshot_as_png()
        finally:
            driver.quit()
            lab.terminate()
            lab.wait(timeout=20)
    from PIL import Image

    Image.open(io.BytesIO(png)).convert("RGB").save(out, quality=85, optimize=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jupyter", required=True, help="the scratch JupyterLab's jupyter executable")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "notebook_jupyterlab.jpg")
    args = p.parse_args(argv)
    capture(args.out, args.jupyter)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
