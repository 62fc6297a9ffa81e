"""make bench: every script in bench/ is in run_all's plan or named as run by hand (run_all
refuses to start otherwise; a new benchmark once broke make bench that way, found only on a
bare machine)."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, 'bench'))
import run_all  # noqa: E402


def test_every_benchmark_is_planned_or_by_hand():
    assert run_all.unplanned(run_all.plan(6)) == []


def test_a_new_script_is_caught(tmp_path, monkeypatch):
    for f in os.listdir(run_all.HERE):
        if f.endswith('.py'):
            (tmp_path / f).write_text('')
    (tmp_path / 'new_bench.py').write_text('')
    monkeypatch.setattr(run_all, 'HERE', str(tmp_path))
    assert run_all.unplanned(run_all.plan(6)) == ['new_bench.py']
