"""Fast guards of biodyn.report (issue 24): the configuration reader, the study set-up, the page
template and each section built from small inputs, not through a whole rendered report.

The figures are not encoded: ``biodyn.report._figure`` is replaced by a recorder that keeps the
figure and its caption (the PNG encoding belongs to ``report_sections`` and has its own tests;
the whole page in Chromium is ``test_report.py``'s). Every value is checked against an
independent source: the configuration file form the module docstring documents (typed in again
here), published SHA-256 test vectors (FIPS 180-2), the grid written out by hand, and one-set
calls of the analysis functions (``modes``, ``absorbed_power``, ``exposure``, ``monte_carlo``)
made here rather than through the section. Every input is built inside its test (mutmut credits
only the first test that runs a module-scoped fixture).
"""

from __future__ import annotations

import hashlib
import html
import json
import re
from pathlib import Path

import matplotlib.pyplot as plt
import matplotlib.text
import numpy as np
import pytest

import biodyn
from biodyn import report
from biodyn.data import data_path
from biodyn.errors import BiodynError
from biodyn.models import builtin_path

#: FIPS 180-2, appendix B.1: SHA-256("abc")
SHA_ABC = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
F = (1.0, 30.0, 1.0)


@pytest.fixture
def figures(monkeypatch):
    """Record (figure, caption) instead of encoding a PNG; close the figures afterwards."""
    got: list[tuple[object, str]] = []

    from matplotlib.figure import Figure

    def record(fig, alt):
        fig = getattr(fig, "figure", fig)  # a Plot: its Figure, as report_sections._figure does
        assert isinstance(fig, Figure), alt  # the real encoder needs a figure to save
        got.append((fig, alt))
        return f"<figure>{html.escape(alt)}</figure>"

    monkeypatch.setattr(report, "_figure", record)
    yield got
    plt.close("all")


def _write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _rows(table: str) -> list[list[str]]:
    body = table.split("<tbody>")[1]
    return [
        [html.unescape(c) for c in re.findall(r"<td>(.*?)</td>", r)]
        for r in re.findall(r"<tr>(.*?)</tr>", body)
    ]


def _header(table: str) -> list[str]:
    return [html.unescape(h) for h in re.findall(r"<th>(.*?)</th>", table)]


def _caption(table: str) -> str:
    return html.unescape(re.search(r"<caption>(.*?)</caption>", table).group(1))


def _tables(body: list[str]) -> list[str]:
    return [b for b in body if b.startswith("<table>")]


# ---------------------------------------------------------------- the configuration file
def test_defaults_are_the_documented_standard_study():
    cfg = report.ReportConfig()
    assert cfg.model == "fas7" and cfg.params == () and cfg.title == "" and cfg.seed == 0
    assert cfg.sections == ("model", "responses", "modes", "power", "exposure")
    assert report.STANDARD == cfg.sections
    assert cfg.frequency == (1.0, 200.0, 1.0) and cfg.layer is None
    assert dict(cfg.exposure) == dict(cfg.montecarlo) == dict(cfg.fit) == dict(cfg.walking) == {}
    assert cfg.config_file == "" and cfg.base_dir == "."
    assert report.SECTIONS == ("model", "responses", "modes", "power", "layer", "exposure",
                               "montecarlo", "fit", "walking")  # fmt: skip


def test_minimal_file_gives_the_defaults(tmp_path):
    p = _write(tmp_path, "[report]\n")
    cfg = report.load_config(p)
    assert cfg == report.ReportConfig(config_file=str(p), base_dir=str(tmp_path))
    assert isinstance(cfg.frequency[0], float) and isinstance(cfg.seed, int)


def test_every_documented_key_is_read(tmp_path):
    p = _write(
        tmp_path,
        '[report]\ntitle = "mat"\nmodel = "my_fas7.toml"\nparams = ["alpha", "beta"]\nseed = 7\n'
        'sections = ["modes"]\n'
        "[frequency]\nfmin = 2\nfmax = 50\ndf = 0.5\n"
        "[layer]\nstiffness = 50000\ndamping = 200\nmass = 1\n"
        '[exposure]\nrecord = "plate.csv"\nweighting = "Wh"\nduration_h = 4.0\nchannel = 2\n'
        "[montecarlo]\nn = 20\nsd = 0.1\n"
        '[fit]\ndata = "c.csv"\nweights = "beta"\nmaxiter = 3\npopsize = 2\nls_max_nfev = 4\n'
        '[walking]\nrecord = "g.csv"\nmax_strides = 2\nform = "fourier"\nwindow = [1, 2.5]\n'
        "whole_record = false\ntime_column = 1\nforce_column = 3\n",
    )
    cfg = report.load_config(p)
    assert cfg.title == "mat" and cfg.model == "my_fas7.toml" and cfg.params == ("alpha", "beta")
    assert cfg.seed == 7
    # the tables named add their sections, in this order, after the ones asked for
    assert cfg.sections == ("modes", "layer", "montecarlo", "fit", "walking")
    assert cfg.frequency == (2.0, 50.0, 0.5)
    assert all(type(x) is float for x in (*cfg.frequency, *cfg.layer))
    assert cfg.layer == (5e4, 200.0, 1.0)
    assert dict(cfg.exposure) == {"record": "plate.csv", "weighting": "Wh", "duration_h": 4.0,
                                  "channel": 2}  # fmt: skip
    assert dict(cfg.montecarlo) == {"n": 20, "sd": 0.1}
    assert dict(cfg.fit) == {"data": "c.csv", "weights": "beta", "maxiter": 3, "popsize": 2,
                             "ls_max_nfev": 4}  # fmt: skip
    assert cfg.walking["window"] == [1, 2.5] and cfg.walking["whole_record"] is False
    assert cfg.walking["force_column"] == 3 and cfg.walking["record"] == "g.csv"
    assert cfg.config_file == str(p) and cfg.base_dir == str(tmp_path)


def test_a_section_named_is_not_added_twice_and_strings_are_one_item(tmp_path):
    p = _write(tmp_path, '[report]\nparams = "beta"\nsections = ["fit", "layer"]\n'
               '[layer]\nstiffness = 1\ndamping = 2\nmass = 3\n[fit]\ndata = "x"\n')  # fmt: skip
    cfg = report.load_config(p)
    assert cfg.params == ("beta",) and cfg.sections == ("fit", "layer")
    cfg = report.load_config(_write(tmp_path, '[report]\nsections = "montecarlo"\n'))
    assert cfg.sections == ("montecarlo",)


#: (table, key, a value of the documented type, a wrong value, the type named in the message)
KEYS = [
    ("report", "title", '"t"', "1", "a string"),
    ("report", "model", '"fas7"', "1", "a string"),
    ("report", "params", '["a"]', "1", "a string or a list"),
    ("report", "params", '"a"', "1.5", "a string or a list"),
    ("report", "seed", "3", '"3"', "an integer"),
    ("report", "seed", "3", "1.0", "an integer"),
    ("report", "seed", "3", "true", "an integer"),
    ("report", "sections", '["model"]', "2", "a string or a list"),
    ("frequency", "fmin", "1", '"a"', "a number"),
    ("frequency", "fmax", "10.5", "true", "a number"),
    ("frequency", "df", "1", "[1]", "a number"),
    ("layer", "stiffness", "1", '"s"', "a number"),
    ("layer", "damping", "1.0", "false", "a number"),
    ("layer", "mass", "1", "[]", "a number"),
    ("exposure", "record", '"r.csv"', "1", "a string"),
    ("exposure", "weighting", '"Wk"', "1", "a string"),
    ("exposure", "duration_h", "4", '"4"', "a number"),
    ("exposure", "channel", "2", "2.0", "a string or an integer"),
    ("exposure", "channel", '"z"', "true", "a string or an integer"),
    ("exposure", "n", "None", "2.5", "an integer"),
    ("exposure", "sd", "None", '"x"', "a number"),
    ("exposure", "from_fit", "None", "1", "a string"),
    ("montecarlo", "n", "20", "20.0", "an integer"),
    ("montecarlo", "sd", "0.1", '"x"', "a number"),
    ("fit", "data", '"c.csv"', "1", "a string"),
    ("fit", "weights", '"alpha"', "1", "a string"),
    ("fit", "maxiter", "3", "3.5", "an integer"),
    ("fit", "popsize", "3", "false", "an integer"),
    ("fit", "ls_max_nfev", "3", '"3"', "an integer"),
    ("walking", "record", '"g.csv"', "1", "a string"),
    ("walking", "max_strides", "2", "2.5", "an integer"),
    ("walking", "form", '"fourier"', "1", "a string"),
    ("walking", "window", "[1, 2]", '"1-2"', "a list"),
    ("walking", "whole_record", "true", "1", "true or false"),
    ("walking", "time_column", "1", "true", "an integer"),
    ("walking", "force_column", "2", "2.0", "an integer"),
]
NEEDS = {"layer": "stiffness = 1\ndamping = 1\nmass = 1\n"}


@pytest.mark.parametrize(("table", "key", "good", "bad", "names"), KEYS)
def test_each_key_takes_its_documented_type_and_names_it(tmp_path, table, key, good, bad, names):
    head = "[report]\n" if table != "report" else ""

    def toml(value):
        rest = "".join(f"{line}\n" for line in NEEDS.get(table, "").splitlines()
                       if not line.startswith(key))  # fmt: skip
        return f"{head}[{table}]\n{key} = {value}\n{rest}"

    if good != "None":
        report.load_config(_write(tmp_path, toml(good)))
    p = _write(tmp_path, toml(bad), "bad.toml")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    value = str(exc.value)
    assert value.startswith(f"{p}: [{table}] {key} must be {names}; got ")
    assert "\n" not in value


def test_unknown_tables_keys_and_sections_are_named_with_what_is_known(tmp_path):
    p = _write(tmp_path, "[report]\n[plots]\nx = 1\n")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == (f"{p}: unknown table [plots]; known: report, frequency, layer, "
                              "exposure, montecarlo, fit, walking")  # fmt: skip
    p = _write(tmp_path, "[report]\n[frequency]\nzeta = 1\nalpha = 2\n")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == f"{p}: [frequency] has unknown key 'alpha'; allowed: df, fmax, fmin"
    p = _write(tmp_path, "frequency = 1\n")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == f"{p}: [frequency] must be a table"
    p = _write(tmp_path, '[report]\nsections = ["modes", "everything", "more"]\n')
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == (f"{p}: unknown section 'everything'; known: model, responses, "
                              "modes, power, layer, exposure, montecarlo, fit, walking")  # fmt: skip


@pytest.mark.parametrize(
    ("window", "ok"),
    [("[1, 2]", True), ("[1.5, 2]", True), ("[1]", False), ("[1, 2, 3]", False),
     ("[true, 2]", False), ("[1, false]", False), ('["a", 2]', False), ("[1, [2]]", False)],
)  # fmt: skip
def test_walking_window_is_two_numbers(tmp_path, window, ok):
    p = _write(tmp_path, f"[report]\n[walking]\nwindow = {window}\n")
    if ok:
        assert report.load_config(p).walking["window"] == json.loads(window)
        return
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value).startswith(f"{p}: [walking] window must be [t0, t1] in seconds; got [")


@pytest.mark.parametrize(("n", "ok"), [(1, False), (2, True), (100_000, True), (100_001, False)])
def test_montecarlo_draws_are_bounded_as_documented(tmp_path, n, ok):
    assert report.MAX_REPORT_DRAWS == 100_000
    p = _write(tmp_path, f"[report]\n[montecarlo]\nn = {n}\n")
    if ok:
        assert report.load_config(p).montecarlo["n"] == n
        return
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == f"{p}: [montecarlo] n must be 2..100000; got {n}"


def test_exposure_keys_are_checked_before_any_work(tmp_path):
    # the [exposure] table goes through report_exposure's checks (n needs duration_h)
    p = _write(tmp_path, "[report]\n[exposure]\nn = 10\n")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value).startswith(f"{p}: [exposure] n (exposure with uncertainty) needs")
    # [exposure] n has report_exposure's own bounds, not [montecarlo]'s
    from biodyn.report_exposure import MAX_EXPOSURE_DRAWS

    p = _write(tmp_path, "[report]\n[exposure]\nn = 1\nduration_h = 2.0\n")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == f"{p}: [exposure] n must be 2..{MAX_EXPOSURE_DRAWS}; got 1"
    # the same n is the [montecarlo] table's own business, not [exposure]'s
    assert report.load_config(_write(tmp_path, "[report]\n[montecarlo]\nn = 10\n"))


@pytest.mark.parametrize(
    ("keys", "missing"),
    [("stiffness = 1", "damping, mass"), ("damping = 1", "stiffness, mass"),
     ("mass = 1", "stiffness, damping"), ("stiffness = 1\nmass = 1", "damping")],
)  # fmt: skip
def test_layer_names_what_is_missing(tmp_path, keys, missing):
    p = _write(tmp_path, f"[report]\n[layer]\n{keys}\n")
    with pytest.raises(BiodynError) as exc:
        report.load_config(p)
    assert str(exc.value) == (f"{p}: [layer] needs stiffness (N/m), damping (N s/m) and mass "
                              f"(kg); missing {missing}")  # fmt: skip


# ---------------------------------------------------------------- helpers
def test_a_folder_is_not_a_report_configuration(tmp_path):
    with pytest.raises(BiodynError) as exc:
        report.load_config(tmp_path)
    assert "report configuration" in str(exc.value)


def test_sha256_is_the_published_digest(tmp_path):
    p = tmp_path / "abc.txt"
    p.write_bytes(b"abc")
    assert report._sha256(p) == SHA_ABC
    assert report._sha256(str(p)) == SHA_ABC


def test_pre_escapes_its_text():
    assert report._pre('a < b & "c"') == "<pre>a &lt; b &amp; &quot;c&quot;</pre>"


def test_files_are_relative_to_the_configuration_file(tmp_path):
    cfg = report.ReportConfig(config_file=str(tmp_path / "s.toml"), base_dir=str(tmp_path))
    assert report._resolve(cfg, "r.csv") == str(tmp_path / "r.csv")
    assert report._resolve(cfg, "/abs/r.csv") == "/abs/r.csv"
    # without a configuration file (the command line's study) a name is as given
    assert report._resolve(report.ReportConfig(base_dir=str(tmp_path)), "r.csv") == "r.csv"


def test_page_template_escapes_and_orders_title_provenance_body():
    page = report._page("a <b>", [("k&", "v")], ["<h2>One</h2>", "<p>x</p>"])
    assert page.startswith("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>")
    assert "<title>a &lt;b&gt;</title>" in page and "<h1>a &lt;b&gt;</h1>" in page
    assert page.endswith("<h2>One</h2><p>x</p></body></html>\n")
    prov = page[page.index('<div class="prov">') : page.index("</div>")]
    assert _caption(prov) == "Provenance of every number on this page"
    assert _header(prov) == ["item", "value"] and _rows(prov) == [["k&", "v"]]
    assert page.index("<h1>") < page.index('<div class="prov">') < page.index("<h2>One</h2>")
    assert f"<style>{report._CSS}</style>" in page


# ---------------------------------------------------------------- the study
def test_study_loads_sets_grid_and_provenance(tmp_path):
    import matplotlib
    import scipy

    cfg = report.ReportConfig(params=("beta", "alpha"), frequency=(1.0, 2.0, 0.1), seed=4)
    st = report._study(cfg, "biodyn report x")
    fas7 = biodyn.models.fas7()
    assert st.model.name == "fas7" and st.model_file == str(builtin_path("fas7"))
    assert [s.set_name for s in st.sets] == ["beta", "alpha"]
    np.testing.assert_array_equal(np.asarray(st.sets[0]), np.asarray(fas7.parameters("beta")))
    # (2 - 1) / 0.1 is 9.999999999999998 in floating point: still 11 points, ending at 2
    assert st.f.size == 11 and st.f[-1] == pytest.approx(2.0, abs=1e-12)
    np.testing.assert_allclose(st.f, np.linspace(1.0, 2.0, 11), atol=1e-12)
    assert st.df == 0.1 and st.layered is None and st.cfg is cfg
    prov = dict(st.provenance)
    assert [k for k, _ in st.provenance] == [
        "biodyn", "python / numpy / scipy / matplotlib", "command line", "generated (UTC)",
        "seed", "model", "model file sha256", "parameters beta", "parameters alpha",
    ]  # fmt: skip
    import platform

    assert prov["biodyn"] == biodyn.__version__
    assert prov["python / numpy / scipy / matplotlib"] == (
        f"{platform.python_version()} / {np.__version__} / {scipy.__version__} / "
        f"{matplotlib.__version__}"
    )
    assert prov["command line"] == "biodyn report x" and prov["seed"] == "4"
    assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d", prov["generated (UTC)"])
    assert prov["model"] == f"fas7: {builtin_path('fas7')}"
    digest = hashlib.sha256(builtin_path("fas7").read_bytes()).hexdigest()
    assert prov["model file sha256"] == digest
    src = fas7.parameter_set("alpha").source
    assert prov["parameters alpha"] == f"set alpha of {builtin_path('fas7')} ({src})"
    # the Python API's study names itself; the default set when none is given
    st = report._study(report.ReportConfig(frequency=F), "")
    assert dict(st.provenance)["command line"] == "(Python API)"
    assert [s.set_name for s in st.sets] == [fas7.default_set]


def test_study_reads_files_relative_to_the_configuration(tmp_path):
    from biodyn.model import write_parameter_file

    fas7 = biodyn.models.fas7()
    (tmp_path / "m.toml").write_bytes(builtin_path("fas7").read_bytes())
    soft = fas7.parameters("beta").replace(k_e=3e4)
    write_parameter_file(tmp_path / "soft.toml", fas7, soft, source="test")
    conf = _write(tmp_path, "[report]\n", "s.toml")
    cfg = report.ReportConfig(model="m.toml", params=("soft.toml",), frequency=F,
                              config_file=str(conf), base_dir=str(tmp_path))  # fmt: skip
    st = report._study(cfg, "c")
    assert st.model_file == str(tmp_path / "m.toml")
    np.testing.assert_allclose(np.asarray(st.sets[0]), np.asarray(soft))
    prov = st.provenance
    sha = hashlib.sha256
    assert prov[5] == ("model", f"fas7: {tmp_path / 'm.toml'}")
    assert prov[6] == ("model file sha256", sha((tmp_path / "m.toml").read_bytes()).hexdigest())
    assert prov[7] == ("configuration", f"{conf} sha256 {sha(conf.read_bytes()).hexdigest()}")
    path = tmp_path / "soft.toml"
    assert prov[8] == (f"parameters {st.sets[0].set_name}",
                       f"{path} sha256 {sha(path.read_bytes()).hexdigest()}")  # fmt: skip
    with pytest.raises(BiodynError) as exc:
        report._study(report.ReportConfig(params=("nope.toml",)), "")
    assert (
        str(exc.value) == "--params 'nope.toml' is neither a set of fas7 (alpha, beta) nor a file"
    )


def test_a_model_without_a_default_set_needs_params(tmp_path):
    from tests.conftest import SDOF_TOML

    path = tmp_path / "nodef.toml"
    path.write_text(SDOF_TOML.format(mass=10.0).replace('default_set = "nominal"\n', ""))
    m = biodyn.load_model(path)
    assert not m.default_set
    with pytest.raises(BiodynError) as exc:
        report._study(report.ReportConfig(model=str(path)), "")
    assert str(exc.value) == f"model {m.name} has no default parameter set; give --params"


@pytest.mark.parametrize("grid", [(-1.0, 10.0, 1.0), (10.0, 10.0, 1.0), (10.0, 5.0, 1.0),
                                  (1.0, 10.0, 0.0), (1.0, 10.0, -1.0)])  # fmt: skip
def test_bad_grid_is_refused(grid):
    with pytest.raises(BiodynError) as exc:
        report._study(report.ReportConfig(frequency=grid), "")
    assert str(exc.value) == f"frequency grid needs 0 <= fmin < fmax and df > 0; got {grid}"


def test_grid_from_zero_is_allowed():
    st = report._study(report.ReportConfig(frequency=(0.0, 3.0, 1.0)), "")
    np.testing.assert_array_equal(st.f, [0.0, 1.0, 2.0, 3.0])


def test_layer_and_the_parameters_on_it():
    cfg = report.ReportConfig(params=("alpha",), frequency=F, layer=(5e4, 200.0, 0.5))
    st = report._study(cfg, "")
    fas7 = biodyn.models.fas7()
    mat = biodyn.add_layer(fas7, stiffness=5e4, damping=200.0, mass=0.5)
    assert st.layered.parameter_names == mat.parameter_names
    np.testing.assert_allclose(st.layered.mass_matrix(), mat.mass_matrix())
    p = st.on_layer(st.sets[0])
    np.testing.assert_allclose(np.asarray(p), np.asarray(mat.parameters("alpha")))
    # a set the layered model does not know (a file's): the set's values, then k and c
    other = fas7.parameters("alpha").replace(k_e=3e4)
    assert other.set_name not in mat.parameter_set_names
    q = st.on_layer(other)
    np.testing.assert_allclose(np.asarray(q), [*np.asarray(other), 5e4, 200.0])


# ---------------------------------------------------------------- the sections
def _st(**kw):
    kw.setdefault("frequency", F)
    return report._study(report.ReportConfig(**kw), "guards")


def test_model_section_table_and_numbered_sources(figures):
    st = _st(params=("alpha", "beta"))
    body = report._model_section(st)
    fas7 = biodyn.models.fas7()
    assert body[0] == "<h2>Model</h2>"
    assert body[1] == f"<p>{html.escape(fas7.description)}</p>"
    assert [alt for _, alt in figures] == ["fas7 in its static posture"]
    (table,) = _tables(body)
    assert _caption(table) == "Parameter values"
    assert _header(table) == ["parameter", "unit", "alpha", "beta", "source (note)"]
    a, b = fas7.parameters("alpha"), fas7.parameters("beta")
    sources = list(dict.fromkeys(s for i in range(len(a)) for s in (a.sources[i], b.sources[i])))
    rows = _rows(table)
    assert [r[0] for r in rows] == list(fas7.parameter_names)
    for i, r in enumerate(rows):
        assert r[1] == a.units[i]
        assert float(r[2]) == pytest.approx(float(np.asarray(a)[i]), rel=5e-4)
        assert float(r[3]) == pytest.approx(float(np.asarray(b)[i]), rel=5e-4)
        marks = dict.fromkeys(str(sources.index(s) + 1) for s in (a.sources[i], b.sources[i]))
        assert r[4] == ", ".join(marks)
    notes = re.findall(r"<li>(.*?)</li>", body[-1])
    assert body[-1].startswith('<ol class="notes">') and body[-1].endswith("</ol>")
    assert [html.unescape(n) for n in notes] == [s or "not given" for s in sources]
    assert (
        body[-1]
        == '<ol class="notes">'
        + "".join(f"<li>{html.escape(s or 'not given')}</li>" for s in sources)
        + "</ol>"
    )


def test_modes_section_rows_are_the_modes_of_each_set(figures):
    from biodyn.vibration.modal import modes

    st = _st(params=("alpha", "beta"))
    body = report._modes_section(st)
    fas7 = biodyn.models.fas7()
    assert body[0] == "<h2>Modes</h2>"
    assert [alt for _, alt in figures] == [
        "fas7 alpha: undamped mode shapes",
        "fas7 beta: undamped mode shapes",
        "fas7 alpha, beta: modes compared",
    ]
    (table,) = _tables(body)
    assert _caption(table) == "Damped modes"
    assert _header(table) == ["set", "mode", "damped natural frequency (Hz)", "damping ratio"]
    want = []
    for name in ("alpha", "beta"):
        m = modes(fas7, name)
        for j, (fd, z) in enumerate(zip(m.damped_natural_frequencies_hz, m.damping_ratios,
                                        strict=True)):  # fmt: skip
            want.append([name, str(j + 1), f"{fd:.4g}", f"{z:.4g}"])
    assert _rows(table) == want
    # one set: no comparison figure
    figures.clear()
    report._modes_section(_st(params=("beta",)))
    assert [alt for _, alt in figures] == ["fas7 beta: undamped mode shapes"]


def test_power_section_shares_and_overlay(figures):
    from biodyn.vibration.power import absorbed_power

    st = _st(params=("alpha", "beta"), frequency=(0.0, 30.0, 1.0))
    body = report._power_section(st)
    fas7 = biodyn.models.fas7()
    assert body[0] == "<h2>Absorbed power</h2>"
    stacked = ("power absorbed per element (stacked shares; the elements under 5 % again on a "
               "log axis)")  # fmt: skip
    assert [alt for _, alt in figures] == [
        "fas7 alpha, beta: power absorbed per element",
        f"fas7 alpha: {stacked}",
        f"fas7 beta: {stacked}",
    ]
    (table,) = _tables(body)
    assert _caption(table) == "Share of the absorbed power per element (sum over the grid)"
    assert _header(table) == ["set", *fas7.element_names]
    f = np.arange(1.0, 31.0)  # the positive frequencies of the grid
    for row, name in zip(_rows(table), ("alpha", "beta"), strict=True):
        pw = absorbed_power(fas7, f, name).power
        share = pw.sum(axis=0) / pw.sum()
        assert row == [name, *(f"{100 * x:.2f} %" for x in share)]
        assert sum(float(x.rstrip(" %")) for x in row[1:]) == pytest.approx(100.0, abs=0.05)
    # the overlay draws both sets on one axis; one set has no overlay
    labels = [ln.get_label() for ax in figures[0][0].axes for ln in ax.get_lines()]
    assert "alpha a" in labels and "beta a" in labels
    figures.clear()
    report._power_section(_st(params=("beta",)))
    assert [alt for _, alt in figures] == [f"fas7 beta: {stacked}"]


def _tone_file(tmp_path, seconds=2.0, fs=400.0, amp=1.5, f=10.0):
    t = np.arange(int(seconds * fs)) / fs
    a = amp * np.sin(2 * np.pi * f * t)
    p = tmp_path / "plate.csv"
    lines = ["time_s,z_ms2,x_ms2"] + [f"{ti:.6f},{ai:.9g},0" for ti, ai in zip(t, a, strict=True)]
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


def test_exposure_section_rows_are_one_set_exposures(tmp_path, monkeypatch, figures):
    import biodyn.report_exposure as rx
    from biodyn.vibration.exposure import exposure, read_acceleration

    side = _spy(monkeypatch, rx, "exposure_side_by_side")
    extras = _spy(monkeypatch, rx, "exposure_extras")
    rec_path = _tone_file(tmp_path)
    conf = _write(tmp_path, "[report]\n", "s.toml")
    st = _st(params=("alpha", "beta"), exposure={"record": "plate.csv", "weighting": "Wh",
             "duration_h": 2.0, "channel": 2}, config_file=str(conf), base_dir=str(tmp_path))  # fmt: skip
    body = report._exposure_section(st)
    assert body[0] == "<h2>Exposure</h2>"
    assert body[-1] == '<p class="note">A record labelled SYNTHETIC is not a measurement.</p>'
    rec = read_acceleration(rec_path, channel="2")
    assert st.provenance[-1] == ("exposure record", f"{rec_path} sha256 {rec.sha256}")
    digest = hashlib.sha256(rec_path.read_bytes()).hexdigest()
    assert rec.sha256 == digest
    assert figures[0][1] == "fas7 alpha, beta: Wh-weighted exposure on one scale"
    table = next(t for t in _tables(body) if "-weighted exposure (ISO 2631-1" in t)
    assert _caption(table) == (f"Wh-weighted exposure (ISO 2631-1:1997 6.1, 6.3.1, 6.3.2) to "
                               f"{rec.source}")  # fmt: skip
    assert _header(table) == ["set", "variant", "location", "a_w (m/s2)", "MTVV (m/s2)",
                              "VDV (m/s1.75)", "A(8) for 2 h (m/s2)"]  # fmt: skip
    fas7 = biodyn.models.fas7()
    want = []
    for name in ("alpha", "beta"):
        r = exposure(fas7, rec, name, weighting="Wh", duration_h=2.0)
        for i, loc in enumerate(r.locations):
            vals = (r.rms_ms2[i], r.mtvv_ms2[i], r.vdv_ms175[i], r.a8_ms2[i])
            want.append([name, "no layer", loc, *(f"{v:.4g}" for v in vals)])
    assert _rows(table) == want
    # the plate row of a 1.5 m/s^2 sine: a_w = |W(10 Hz)| A / sqrt 2, A(8) = a_w sqrt(2 / 8)
    from biodyn.vibration.weighting import frequency_weighting

    aw = abs(frequency_weighting("Wh", 10.0)) * 1.5 / np.sqrt(2)
    assert float(want[0][3]) == pytest.approx(aw, rel=1e-3)
    assert float(want[0][6]) == pytest.approx(aw / 2, rel=1e-3)
    # the side-by-side and verdict parts get this weighting, record and duration
    assert side[0]["args"][0] == "Wh" and side[0]["args"][1].source == rec.source
    args = extras[0]["args"]
    assert args[0] is st and args[2] == "Wh" and args[3] == 2.0 and args[1].source == rec.source
    done = args[4]
    assert [(d[0], d[1]) for d in done] == [("alpha", "no layer"), ("beta", "no layer")]
    assert [d[4].params_label for d in done] == ["alpha", "beta"]
    for part in (side[0]["result"], extras[0]["result"]):
        assert "".join(part) in "".join(body)


def test_exposure_section_reads_a_two_column_record_without_a_channel(tmp_path, figures):
    t = np.arange(400) / 200.0
    path = tmp_path / "two.csv"
    path.write_text("time_s,a\n" + "".join(f"{x:.6f},{np.sin(2 * np.pi * 5 * x):.9g}\n"
                                            for x in t), encoding="utf-8")  # fmt: skip
    conf = _write(tmp_path, "[report]\n", "s.toml")
    st = _st(params=("alpha",), exposure={"record": "two.csv"}, config_file=str(conf),
             base_dir=str(tmp_path))  # fmt: skip
    report._exposure_section(st)
    assert st.provenance[-1][0] == "exposure record"
    assert st.provenance[-1][1].startswith(f"{path} sha256 ")


def test_exposure_section_defaults_example_record_wk_and_layer(figures):
    from biodyn.vibration.exposure import EXAMPLE_FILE, example_record, exposure

    st = _st(params=("beta",), layer=(5e4, 200.0, 0.5))
    body = report._exposure_section(st)
    rec = example_record()
    digest = hashlib.sha256(data_path(EXAMPLE_FILE).read_bytes()).hexdigest()
    assert st.provenance[-1] == ("exposure record", f"{rec.source} sha256 {digest}")
    assert figures[0][1] == "fas7 beta (no layer), beta (layer): Wk-weighted exposure on one scale"
    table = next(t for t in _tables(body) if "-weighted exposure (ISO 2631-1" in t)
    assert _header(table)[-1] == "VDV (m/s1.75)"  # no A(8) column without duration_h
    fas7 = biodyn.models.fas7()
    mat = biodyn.add_layer(fas7, stiffness=5e4, damping=200.0, mass=0.5)
    rows = _rows(table)
    bare = exposure(fas7, rec, "beta")
    on = exposure(mat, rec, "beta")
    assert bare.weighting == "Wk"
    n = len(bare.locations)
    assert [r[1] for r in rows] == ["no layer"] * n + ["layer"] * len(on.locations)
    assert [float(r[3]) for r in rows[:n]] == pytest.approx(bare.rms_ms2.tolist(), rel=5e-4)
    assert [float(r[3]) for r in rows[n:]] == pytest.approx(on.rms_ms2.tolist(), rel=5e-4)
    assert [r[2] for r in rows[n:]] == list(on.locations)


def test_montecarlo_section_defaults_and_seed(figures):
    from biodyn.uncertainty.montecarlo import monte_carlo

    st = _st(params=("beta",), seed=3, frequency=(5.0, 25.0, 5.0), montecarlo={"n": 6})
    body = report._montecarlo_section(st)
    assert body[0] == "<h2>Monte Carlo</h2>"
    assert body[-1] == '<p class="note">Draws seeded with 3.</p>'
    assert [alt for _, alt in figures] == ["fas7 beta: 6 Monte Carlo draws"]
    fig = figures[0][0]
    # the drawn envelope is that of 6 draws at the documented sd = 0.2 with the study's seed
    fas7 = biodyn.models.fas7()
    mc = monte_carlo(fas7, "beta", n=6, sd=0.2, seed=3, label="beta")
    other = monte_carlo(fas7, "beta", n=6, sd=0.1, seed=3, label="beta")
    from biodyn.plots.fitting import plot_monte_carlo

    def ydata(f):
        return [np.asarray(ln.get_ydata(), float) for ax in f.axes for ln in ax.get_lines()]

    def fills(f):
        return [np.asarray(c.get_paths()[0].vertices) for ax in f.axes for c in ax.collections]

    ref, off = plot_monte_carlo(mc), plot_monte_carlo(other)
    ref_fig = getattr(ref, "figure", ref)
    assert [ax.get_title() for ax in fig.axes] == [ax.get_title() for ax in ref_fig.axes]
    texts = [[t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend() else []
             for ax in fig.axes]  # fmt: skip
    assert texts == [[t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend()
                     else [] for ax in ref_fig.axes]  # fmt: skip
    for a, b in zip(ydata(fig), ydata(ref), strict=True):
        np.testing.assert_allclose(a, b)
    for a, b in zip(fills(fig), fills(ref), strict=True):
        np.testing.assert_allclose(a, b)
    assert any(not np.allclose(a, b) for a, b in zip(fills(fig), fills(off), strict=True))
    # sd from the configuration
    figures.clear()
    report._montecarlo_section(_st(params=("beta",), seed=3, frequency=(5.0, 25.0, 5.0),
                                   montecarlo={"n": 6, "sd": 0.1}))  # fmt: skip
    for a, b in zip(fills(figures[0][0]), fills(off), strict=True):
        np.testing.assert_allclose(a, b)
    # n defaults to 100 draws
    figures.clear()
    report._montecarlo_section(_st(params=("beta",), frequency=(5.0, 10.0, 5.0)))
    assert [alt for _, alt in figures] == ["fas7 beta: 100 Monte Carlo draws"]


class _Stop(Exception):
    """Raised by a spy once it has recorded the call (the long computation is not run)."""


def _spy(monkeypatch, module, name, *, stop=False):
    """Record every call of ``module.name`` (and its result), optionally stopping there."""
    calls: list[dict] = []
    real = getattr(module, name)

    def spy(*args, **kwargs):
        calls.append({"args": args, "kwargs": kwargs})
        if stop:
            raise _Stop
        calls[-1]["result"] = out = real(*args, **kwargs)
        return out

    monkeypatch.setattr(module, name, spy)
    return calls


def test_fit_section_documented_defaults(tmp_path, monkeypatch, figures):
    import biodyn.fitting.identification as ident

    calls = _spy(monkeypatch, ident, "fit", stop=True)
    curves = data_path("fas7_synthetic_beta.csv")
    st = _st(params=("beta",), seed=2, fit={"data": str(curves)})
    with pytest.raises(_Stop):
        report._fit_section(st)
    kw = calls[0]["kwargs"]
    assert calls[0]["args"][0] is st.model and calls[0]["args"][2] == "alpha"
    assert kw["start"] is st.sets[0] and kw["seed"] == 2
    assert (kw["maxiter"], kw["popsize"], kw["ls_max_nfev"]) == (30, 4, 60)
    digest = hashlib.sha256(curves.read_bytes()).hexdigest()
    assert st.provenance[-2] == ("fit data", f"{curves} sha256 {digest}")
    assert st.provenance[-1] == (
        "fit settings",
        "start beta, seed 2, weights alpha, maxiter 30, popsize 4, ls_max_nfev 60",
    )
    with pytest.raises(BiodynError) as exc:
        report._fit_section(_st(params=("beta",)))
    assert str(exc.value) == "the fit section needs [fit] data = 'curves.csv'"


def test_fit_section_runs_the_fit_it_states(tmp_path, monkeypatch, figures):
    import biodyn.fitting.identification as ident

    (tmp_path / "c.csv").write_bytes(data_path("fas7_synthetic_beta.csv").read_bytes())
    conf = _write(tmp_path, "[report]\n", "s.toml")
    budget = {"maxiter": 1, "popsize": 2, "ls_max_nfev": 2}
    calls = _spy(monkeypatch, ident, "fit")
    st = _st(params=("beta",), seed=5, fit={"data": "c.csv", "weights": "beta", **budget},
             config_file=str(conf), base_dir=str(tmp_path))  # fmt: skip
    body = report._fit_section(st)
    kw = calls[0]["kwargs"]
    assert calls[0]["args"][2] == "beta" and kw["seed"] == 5
    assert {k: kw[k] for k in budget} == budget
    assert st.provenance[-1][1] == (
        "start beta, seed 5, weights beta, maxiter 1, popsize 2, ls_max_nfev 2"
    )
    assert st.provenance[-2][1].startswith(f"{tmp_path / 'c.csv'} sha256 ")
    assert body[0] == "<h2>Fit</h2>"
    assert body[1] == (
        "<p>Fit of fas7 to the SYNTHETIC curves of c.csv, started from beta (differential "
        "evolution seeded with 5, then least squares).</p>"
    )
    assert [alt for _, alt in figures] == ["fas7: fit to c.csv (SYNTHETIC curves)"]
    assert body[-1] == report._pre(calls[0]["result"].summary())


def test_walking_section_documented_defaults(monkeypatch, figures):
    import biodyn.walking.api as wapi
    from biodyn.data import walking_grf_path

    calls = _spy(monkeypatch, wapi, "fit_motive_forces", stop=True)
    st = _st(params=("alpha",))
    with pytest.raises(_Stop):
        report._walking_section(st)
    assert calls[0]["kwargs"] == {"max_strides": 3, "form": "fourier", "whole_record": True}
    grf = calls[0]["args"][0]
    path = walking_grf_path()
    digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    assert st.provenance[-2] == ("walking record", f"{path} sha256 {digest}")
    assert st.provenance[-1] == (
        "walking fit settings",
        "time_column 1, force_column 2, max_strides 3, form fourier, whole_record True "
        "(columns counted from 1)",
    )
    ref = wapi.read_grf(path, time_column=1, force_column=2)
    np.testing.assert_array_equal(np.asarray(grf.force), np.asarray(ref.force))
    calls.clear()
    with pytest.raises(_Stop):
        report._walking_section(_st(params=("alpha",), walking={"form": "paper"}))
    assert calls[0]["kwargs"]["form"] == "paper"


def test_walking_section_of_one_stride(tmp_path, monkeypatch, figures):
    import json as _json

    import biodyn.walking.api as wapi
    from biodyn.data import walking_grf_path

    # the shipped record with its columns swapped: the column options must be passed on
    rows = Path(walking_grf_path()).read_text(encoding="utf-8").splitlines()
    out = []
    for line in rows:
        cells = line.split(",")
        out.append(line if line.startswith("#") or len(cells) < 2 else
                   ",".join([cells[1], cells[0], *cells[2:]]))  # fmt: skip
    (tmp_path / "g.csv").write_text("\n".join(out) + "\n", encoding="utf-8")
    conf = _write(tmp_path, "[report]\n", "s.toml")
    calls = _spy(monkeypatch, wapi, "fit_motive_forces")
    wk = {"record": "g.csv", "max_strides": 1, "whole_record": False, "window": [534, 538.5],
          "time_column": 2, "force_column": 1, "form": "fourier"}  # fmt: skip
    st = _st(params=("alpha",), walking=wk, config_file=str(conf), base_dir=str(tmp_path))
    body = report._walking_section(st)
    kw = calls[0]["kwargs"]
    assert kw == {"max_strides": 1, "form": "fourier", "whole_record": False,
                  "window": (534.0, 538.5)}  # fmt: skip
    assert all(type(x) is float for x in kw["window"])
    ref = wapi.read_grf(walking_grf_path())
    got = calls[0]["args"][0]
    np.testing.assert_allclose(np.asarray(got.force), np.asarray(ref.force))
    assert st.provenance[-1][1] == (
        "time_column 2, force_column 1, max_strides 1, form fourier, whole_record False, "
        "window (534.0, 538.5) (columns counted from 1)"
    )
    assert body[0] == "<h2>Walking fit</h2>"
    assert body[1] == (
        "<p>walk7's motive forces fitted stride by stride to the measured vertical force of "
        "g.csv (our fit; see docs/motive_forces.md).</p>"
    )
    assert [alt for _, alt in figures] == [
        "walk7: measured and simulated T1, first stride of g.csv",
        "walk7: motive forces of the first stride of g.csv",
        "walk7: per-stride fit to g.csv",
    ]
    for fig, alt in figures:  # each figure names the record it was fitted to
        texts = [t.get_text() for t in fig.findobj(matplotlib.text.Text)]
        assert any("g.csv" in t for t in texts), alt
    data = calls[0]["result"].to_dict()
    table = body[-2]
    assert _caption(table) == "walk7 motive-force fit to g.csv (ours; biodyn motive-forces --json)"
    assert _header(table) == ["quantity", "value"]
    labels = {"n_strides": "strides fitted", "r2": "R^2 (median over strides)",
              "rms_error_n": "RMS error (N, median)", "period_s": "stride period (s, median)",
              "next_stride_r2": "next-stride prediction R^2 (median)",
              "max_motive_force_over_body_weight": "largest motive force (body weights)",
              "body_mass_kg": "body mass of the model (kg)"}  # fmt: skip
    want = []
    for k, label in labels.items():
        if data.get(k) is not None:
            v = data[k]
            want.append([label, f"{v:.4g}" if isinstance(v, float) else str(v)])
    assert _rows(table) == want and want[0] == ["strides fitted", "1"]
    assert body[-1] == report._pre(_json.dumps(data, indent=1, default=float))


@pytest.mark.parametrize("window", [(1.0,), "ab", 5.0])
def test_walking_section_refuses_a_bad_window_and_a_missing_record(tmp_path, window, figures):
    st = _st(params=("alpha",), walking={"window": window})
    with pytest.raises(BiodynError) as exc:
        report._walking_section(st)
    assert str(exc.value) == f"[walking] window must be [t0, t1] in seconds; got {window!r}"
    conf = _write(tmp_path, "[report]\n", "s.toml")
    st = _st(params=("alpha",), walking={"record": "none.csv"}, config_file=str(conf),
             base_dir=str(tmp_path))  # fmt: skip
    with pytest.raises(BiodynError) as exc:
        report._walking_section(st)
    assert (
        str(exc.value)
        == f"[walking] record {tmp_path / 'none.csv'} does not exist; give a force file"
    )


# ---------------------------------------------------------------- the page
def test_build_report_runs_the_sections_asked_for_in_page_order(monkeypatch, figures):
    order: list[str] = []
    for name in list(report._BUILDERS):
        monkeypatch.setitem(report._BUILDERS, name,
                            lambda st, n=name: order.append(n) or [f"<h2>{n}</h2>"])  # fmt: skip
    cfg = report.ReportConfig(params=("alpha", "beta"), frequency=F,
                              sections=("modes", "model", "layer"))  # fmt: skip
    page = report.build_report(cfg, command_line="cl")
    # no [layer] table: the layer section is skipped even when named
    assert order == ["model", "modes"]
    assert "<title>fas7 study: alpha, beta</title>" in page
    assert page.index("<h2>model</h2>") < page.index("<h2>modes</h2>")
    assert "<td>cl</td>" in page
    order.clear()
    cfg = report.ReportConfig(title="T", params=("beta",), frequency=F, layer=(5e4, 200.0, 0.5),
                              sections=report.SECTIONS)  # fmt: skip
    page = report.build_report(cfg)
    assert order == list(report.SECTIONS) and "<title>T</title>" in page
    assert "<td>(Python API)</td>" in page


def test_write_report_checks_the_target_first_then_writes_the_page(tmp_path, monkeypatch, figures):
    from biodyn.errors import OutputError

    built = _spy(monkeypatch, report, "build_report")
    cfg = report.ReportConfig(params=("beta",), frequency=F, sections=("modes",))
    with pytest.raises(OutputError) as exc:
        report.write_report(tmp_path / "missing" / "r.html", cfg)
    assert str(exc.value).startswith(f"--out {tmp_path / 'missing' / 'r.html'}: ")
    assert built == []  # refused before the (long) build
    out = report.write_report(tmp_path / "r.html", cfg, command_line="biodyn report x")
    assert out == tmp_path / "r.html"
    assert built[0]["kwargs"] == {"command_line": "biodyn report x"}
    assert out.read_text(encoding="utf-8") == built[0]["result"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.html"]  # no temporary left


def test_parameters_on_a_layer_need_a_layer():
    st = _st(params=("alpha",))
    with pytest.raises(BiodynError) as exc:
        st.on_layer(st.sets[0])
    assert str(exc.value) == "no [layer] in the report configuration"
    st = _st(params=("alpha",), layer=(5e4, 200.0, 0.5))
    st.layered = None  # a layer asked for but not built
    with pytest.raises(BiodynError) as exc:
        st.on_layer(st.sets[0])
    assert str(exc.value) == "no [layer] in the report configuration"


def test_layer_parameters_name_the_report_as_their_source():
    st = _st(params=("alpha",), layer=(5e4, 200.0, 0.5))
    assert st.layered.parameters("alpha").sources[-2:] == ("report [layer]", "report [layer]")
    assert st.layered.description.endswith("on layer (report [layer])")


def test_generated_time_is_utc(monkeypatch):
    import datetime as dt
    import time

    monkeypatch.setenv("TZ", "Etc/GMT-9")  # nine hours east of UTC
    time.tzset()
    try:
        st = _st(params=("alpha",))
        now = dt.datetime.now(dt.UTC).replace(tzinfo=None)
    finally:
        monkeypatch.undo()
        time.tzset()
    stamp = dt.datetime.strptime(dict(st.provenance)["generated (UTC)"], "%Y-%m-%d %H:%M:%S")
    assert abs((now - stamp).total_seconds()) < 120


def test_a_file_without_the_report_table_is_the_default_study(tmp_path):
    # the module docstring: every table optional; without [report], fas7's default set and the
    # five standard sections (plus the layer section a [layer] table adds)
    p = _write(tmp_path, "[layer]\nstiffness = 5e4\ndamping = 200.0\nmass = 0.5\n")
    cfg = report.load_config(p)
    assert cfg.model == "fas7" and cfg.params == ()
    assert cfg.sections == (*report.STANDARD, "layer")
    assert cfg.layer == (5e4, 200.0, 0.5)
    empty = _write(tmp_path, "", "empty.toml")
    assert report.load_config(empty) == report.ReportConfig(
        config_file=str(empty), base_dir=str(tmp_path)
    )
