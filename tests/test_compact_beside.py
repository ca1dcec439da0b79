"""results.compact_beside: the narrow table beside the paper holds the same numbers."""
import numpy as np
import pandas as pd
import pytest

from fishlib import results


def _ours():
    paper = results.paper_table(2)
    rows = paper[paper.controller == "Bang-bang"].copy()
    rows["rmse_pct"] = rows["rmse_pct"] * np.array([1.0, 1.2, 1.05, 0.5])  # 0 %, +20 %, +5 %, -50 %
    return rows[["case", "controller", "n_fish", "deaths", "rmse_pct", "food_g"]]


def test_compact_beside_values_and_shading():
    ours = _ours()
    sty = results.compact_beside(ours)
    df = sty.data
    np.testing.assert_allclose(df[("RMSE [%]", "ours")], ours.rmse_pct)
    np.testing.assert_allclose(df[("food [g]", "paper")], results.paper_table(2).query("controller == 'Bang-bang'").food_g)
    sty._compute()  # apply the styling functions (what to_html does first)
    # only the two RMSE cells beyond 10 % (rows 1 and 3) are shaded
    shaded = sorted(k for k, props in sty.ctx.items() if ("background-color", "#ffd6d6") in props)
    assert shaded == [(1, 5), (3, 5)]
    assert list(df[("", "Case")]) == ["1", "2", "3", "3"]


def test_compact_beside_rejects_table_1():
    with pytest.raises(ValueError, match="table"):
        results.compact_beside(pd.DataFrame(), table=1)
