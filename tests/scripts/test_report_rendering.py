"""What a reader of the report sees: every embedded figure decodes to a complete PNG
identical to the file beside the report, a headless Chromium screenshot of the report shows a
figure, and the Sobol indices carry the right parameter names (labels swapped between
parameters must fail by far more than the estimator's noise)."""

import base64
import csv
import os
import re
import struct
import subprocess
import zlib

import numpy as np
import pytest

import synthetic
from quadmc_report import cli

CHROMIUM = "/usr/bin/chromium"
N_BOOT = 200  # the intervals are checked in test_statistics.py; here only the rendering matters
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("rendering")
    path = synthetic.write(d / "r.h5", n_samples=6)
    out = cli.run(path, str(d / "report"), n_boot=N_BOOT)
    return d / "report", out


def png_chunks(data: bytes):
    """Every chunk of a PNG stream as (type, payload), checking each CRC; raises on a truncated or
    corrupted stream."""
    assert data[:8] == PNG_SIGNATURE, "no PNG signature"
    pos, chunks = 8, []
    while pos < len(data):
        assert pos + 8 <= len(data), "truncated chunk header"
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        end = pos + 8 + length + 4
        assert end <= len(data), f"truncated {kind!r} chunk"
        payload = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[end - 4:end])
        assert crc == zlib.crc32(kind + payload) & 0xFFFFFFFF, f"bad CRC in {kind!r}"
        chunks.append((kind, payload))
        pos = end
    return chunks


def check_png(data: bytes):
    """A complete PNG with a non-empty image: IHDR first, IEND last, nothing after it, the image
    data inflating to height rows of (1 + width * channels) bytes, decodable by matplotlib."""
    import io

    import matplotlib.image as mpimg
    chunks = png_chunks(data)
    assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND", [c[0] for c in chunks]
    width, height, depth, colour = struct.unpack(">IIBB", chunks[0][1][:10])
    assert width > 0 and height > 0 and depth == 8
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    raw = zlib.decompress(b"".join(p for k, p in chunks if k == b"IDAT"))
    assert len(raw) == height * (1 + width * channels)
    img = mpimg.imread(io.BytesIO(data), format="png")
    assert img.shape[:2] == (height, width)
    assert float(img[..., :3].std()) > 0.01, "a blank image"
    return width, height


def embedded_images(html: str):
    return re.findall(r'<img alt="([^"]*)" src="data:image/png;base64,([A-Za-z0-9+/=]*)"', html)


def test_png_check_rejects_a_truncated_image(report):
    """The checker itself: the first figure cut short by one byte, or to half, fails it."""
    outdir, out = report
    data = open(next(iter(out["figures"].values())), "rb").read()
    check_png(data)
    for cut in (data[:-1], data[:len(data) // 2]):
        with pytest.raises(AssertionError):
            check_png(cut)


def test_every_embedded_figure_is_the_complete_png(report):
    outdir, out = report
    html = (outdir / "report.html").read_text()
    images = embedded_images(html)
    assert html.count("<img") == len(images), "an image that is not an embedded PNG"
    assert sorted(k for k, _ in images) == sorted(out["figures"]), "figures missing in the HTML"
    for key, b64 in images:
        data = base64.b64decode(b64, validate=True)
        w, h = check_png(data)
        assert w >= 300 and h >= 200, (key, w, h)
        assert data == open(out["figures"][key], "rb").read(), key


def chromium_or_skip():
    if os.access(CHROMIUM, os.X_OK):
        return
    # scripts/setup installs it unless told not to: in CI its absence is a failure, not a skip.
    if os.environ.get("CI") == "true" and os.environ.get("QUADMC_SETUP_BROWSER", "1") != "0":
        pytest.fail(f"{CHROMIUM} missing in CI although scripts/setup installs it")
    pytest.skip("chromium not installed (scripts/setup installs it)")


def screenshot(html_path, shot, size=(1200, 2000)):
    profile = shot.parent / (shot.stem + "-profile")
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--hide-scrollbars", f"--user-data-dir={profile}",
           f"--screenshot={shot}", f"--window-size={size[0]},{size[1]}", f"file://{html_path}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    assert shot.exists() and shot.stat().st_size > 0, "chromium wrote no screenshot"
    check_png(shot.read_bytes())
    import matplotlib.image as mpimg
    return mpimg.imread(str(shot))[..., :3]


def figure_box(img):
    """Bounding box (rows, columns) of the non-background pixels, the background being the
    colour of the top-left pixel."""
    ink = np.abs(img - img[0, 0]).max(axis=2) > 0.02
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    if rows.size == 0:
        return None
    return (rows[0], rows[-1] + 1), (cols[0], cols[-1] + 1)


def test_chromium_screenshot_shows_a_figure(report, tmp_path):
    """The report's own HTML with everything but its figures hidden (so a figure is on the first
    screen whatever the tables before it): the screenshot must hold a picture the size of a
    figure, with plot-like content (many colours, saturated lines), not a broken-image icon."""
    chromium_or_skip()
    outdir, out = report
    html = (outdir / "report.html").read_text()
    hide = ("<style>body > *:not(figure):not(section), section > *:not(figure) "
            "{display: none !important} figcaption {display: none}</style>")
    page = tmp_path / "figures-only.html"
    page.write_text(html.replace("</head>", hide + "</head>", 1))
    img = screenshot(page, tmp_path / "shot.png")
    box = figure_box(img)
    assert box is not None, "a blank screenshot"
    (r0, r1), (c0, c1) = box
    assert r1 - r0 >= 250 and c1 - c0 >= 350, f"no figure-sized picture: box {box}"
    region = img[r0:r1, c0:c1]
    assert float(region.std()) > 0.05
    colours = np.unique((region.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 100, len(colours)  # anti-aliased lines and fills
    saturated = (region.max(axis=2) - region.min(axis=2)) > 0.3
    assert saturated.sum() > 500, "no coloured plot lines"  # text and tables are grey


def test_chromium_screenshot_of_the_whole_report_is_not_blank(report, tmp_path):
    chromium_or_skip()
    outdir, _ = report
    img = screenshot(outdir / "report.html", tmp_path / "whole.png")
    assert img.shape[0] >= 1000 and img.shape[1] >= 1000
    assert float(img.std()) > 0.05


def test_sobol_indices_keep_their_parameter_names(tmp_path):
    """y = x1 + sqrt(3) x2 + sqrt(6) x3 with x_i uniform on the same range: additive, so
    S1 = ST = (0.1, 0.3, 0.6). Any two labels swapped moves an index by >= 0.2. At N = 4096 base
    rows the bootstrap sd is ~0.015 for S1 and ~0.007 for ST (measured errors 0.029 and 0.021):
    tolerances 0.08 (S1) and 0.04 (ST), about 5 sd; a swap misses them by 2.5x and 5x."""
    n, k = 4096, 3
    rng = np.random.Generator(np.random.PCG64(12))
    a, b = rng.uniform(-1, 1, (n, k)), rng.uniform(-1, 1, (n, k))
    ab = [np.where(np.arange(k) == i, b, a) for i in range(k)]
    design = np.stack([a] + ab + [b], axis=1).reshape(n * (k + 2), k)
    names = ["x1", "x2", "x3"]
    weights = np.sqrt([1.0, 3.0, 6.0])

    def metrics(sample, factors, params, rng):
        out = synthetic.default_metrics(sample, factors, params, rng)
        out["energy_J"] = float(sum(w * params[nm] for w, nm in zip(weights, names)))
        return out

    study = {"name": "sobol-labels", "description": "", "seed": 1,
             "parameters": [{"name": nm, "pointer": f"/x/{nm}",
                             "uniform": {"lower": -1.0, "upper": 1.0}} for nm in names],
             "sampling": {"design": "saltelli", "samples": n}, "factors": {}}
    params = {nm: (f"/x/{nm}", design[:, i]) for i, nm in enumerate(names)}
    path = synthetic.write(tmp_path / "s.h5", n_samples=design.shape[0],
                           variants=synthetic.PAPER_VARIANTS[:1], metric_fn=metrics,
                           params=params, study=study, trajectory_samples=())
    cli.run(path, str(tmp_path / "rep"), n_boot=N_BOOT)
    with open(tmp_path / "rep" / "sensitivity.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["metric"] == "energy_J"]
    assert {r["method"] for r in rows} == {"sobol"}
    got = {r["parameter"]: r for r in rows}
    assert sorted(got) == names
    for nm, true in zip(names, (0.1, 0.3, 0.6)):
        assert float(got[nm]["S1"]) == pytest.approx(true, abs=0.08), (nm, got[nm])
        assert float(got[nm]["ST"]) == pytest.approx(true, abs=0.04), (nm, got[nm])
