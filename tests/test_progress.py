import importlib
import subprocess
import sys


def test_off_mode_silences_bars_even_when_asked():
    code = ("from fishlib.progress import tqdm; import io; s = io.StringIO(); "
            "list(tqdm(range(3), file=s, disable=False)); print(repr(s.getvalue()))")
    env = {"FISHLIB_PROGRESS": "off", "PATH": ""}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "''"
    env["FISHLIB_PROGRESS"] = "text"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert "3/3" in out.stdout


def test_default_is_tqdm_auto(monkeypatch):
    monkeypatch.delenv("FISHLIB_PROGRESS", raising=False)
    import fishlib.progress as p

    importlib.reload(p)
    import tqdm.auto

    assert p.tqdm is tqdm.auto.tqdm
