"""The book's matplotlib style: readable text at the rendered width, a distinct cycle."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from fishlib import style  # noqa: E402


def test_text_px_formula():
    # 9 pt at 100 dpi on a 750 px image shown 730 px wide: 9 * 100/72 * 730/750
    assert style.text_px(9, 100, 750, 730) == pytest.approx(9 * 100 / 72 * 730 / 750)
    # an image narrower than its column is not enlarged
    assert style.text_px(9, 100, 500, 730) == pytest.approx(12.5)
    with pytest.raises(ValueError, match="displayed_px"):
        style.text_px(9, 100, 750, 0)


def test_default_figure_text_is_at_least_9px_in_the_column():
    with style.context():
        fig, axes = plt.subplots(1, 3)  # the most panels per row the book allows
        for ax in axes:
            ax.plot([0, 1], [0, 1], label="a curve")
            ax.set(xlabel="day", ylabel="weight [g]", title="panel")
            ax.legend()
        px = style.smallest_text_px(fig, displayed_px=style.COLUMN_PX)
        plt.close(fig)
    # narrower than the column: shown at its own size, 9 pt at 100 dpi = 12.5 px
    assert style.WIDTH_IN * style.DPI <= style.COLUMN_PX
    assert px == pytest.approx(style.SMALLEST_PT * style.DPI / 72)
    assert px >= 9.0
    # and still >= 9 px in a column as narrow as 540 px
    assert style.text_px(style.SMALLEST_PT, style.DPI, style.WIDTH_IN * style.DPI, 540) >= 9.0


def test_a_too_wide_figure_is_measured_as_too_small():
    # the old chapters' 13-inch figures at 80 dpi with 8 pt ticks: under 9 px in the column
    with matplotlib.rc_context({"xtick.labelsize": 8, "ytick.labelsize": 8}):
        fig, ax = plt.subplots(figsize=(13, 3.6), dpi=80)
        ax.plot([0, 1], [0, 1])
        px = style.smallest_text_px(fig, displayed_px=730)
        plt.close(fig)
    assert px == pytest.approx(8 * 730 / (72 * 13))
    assert px < 9.0


def test_cycle_is_okabe_ito_with_a_line_style_per_colour():
    cycle = list(style.RC["axes.prop_cycle"])
    assert [c["color"] for c in cycle] == list(style.OKABE_ITO.values())
    assert len({c["color"] for c in cycle}) == len(cycle) == 8
    assert len({str(c["linestyle"]) for c in cycle}) == len(cycle)


def test_use_sets_the_global_style():
    with matplotlib.rc_context():
        style.use()
        assert matplotlib.rcParams["xtick.labelsize"] == style.SMALLEST_PT
        assert matplotlib.rcParams["figure.figsize"] == [style.WIDTH_IN, 3.4]
        assert matplotlib.rcParams["axes.prop_cycle"] == style.RC["axes.prop_cycle"]


def test_table_pads_cells_and_rejects_bad_input():
    import pandas as pd

    from fishlib.style import table

    df = pd.DataFrame({"case": ["a"], "x": [1.26]})
    html = table(df, "t1", precision=1).to_html()
    assert "padding" in html and "1.3" in html and "t1" in html
    assert table(df.style, "t2").to_html().count("<tr") == 2  # header and one row, no index column
    with pytest.raises(ValueError, match="data"):
        table([1, 2], "t3")
    with pytest.raises(ValueError, match="uuid"):
        table(df, "")
    with pytest.raises(ValueError, match="flags"):
        table(df, flags=[[True]])
    # flags shade exactly their cells; the default id is derived from the content (same table, same HTML)
    st = table(df, flags=[[False, True]])
    st._compute()
    assert [k for k, props in st.ctx.items() if ("background-color", "#ffd6d6") in props] == [(0, 1)]
    assert table(df).to_html() == table(df.copy()).to_html()
    assert table(df).to_html() != table(df.assign(x=2.0)).to_html()


def test_table_column_formats_headers_and_missing_values():
    import pandas as pd

    from fishlib.style import MISSING, MISSING_NOTE, number_format, table

    # one thousands rule, integers as integers, small values keep two significant digits
    d1 = number_format("d1s2")
    assert [d1(x) for x in (7922.9, 999.95, 0.066, -0.004)] == ["7,922.9", "1,000.0", "0.066", "-0.0040"]
    assert [number_format("d1")(x) for x in (0.066, -0.04, 1234.56)] == ["0.1", "0.0", "1,234.6"]
    assert number_format("s3")(0.0038712) == "0.00387" and number_format("s3")(498.31) == "498"
    assert number_format("+d1")(-4.24) == "-4.2" and number_format("+int")(3) == "+3"
    assert number_format("int")(float("nan")) == MISSING
    for bad in ("d", "s0", "d1s0", "%.1f", 3):
        with pytest.raises(ValueError, match="column format"):
            number_format(bad)
    df = pd.DataFrame({"case": ["a", "b"], "food_g": [14830.2, None], "days": [87, 1234]})
    st = table(df, "t9", columns={"food_g": "d1"}, headers={"food_g": "food [g]"}, caption="Cap.")
    html = st.to_html()
    assert "14,830.2" in html and "1,234" in html and ">87<" in html and "food [g]" in html
    assert "nan" not in html and MISSING in html and f"Cap. {MISSING_NOTE}" in html
    # no note where nothing is missing, or where the caller chose its own na_rep
    assert MISSING_NOTE not in table(df.dropna(), "t10").to_html()
    assert MISSING_NOTE not in table(df, "t11", na_rep="").to_html()
    with pytest.raises(ValueError, match="columns names columns the table lacks"):
        table(df, columns={"weight": "d1"})
    with pytest.raises(ValueError, match="headers"):
        table(df, headers={"weight": "w"})
    with pytest.raises(ValueError, match="na_note"):
        table(df, na_note=3)
