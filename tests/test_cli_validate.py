import subprocess
import sys
from pathlib import Path

QUIRKS = Path(__file__).parent / "data" / "quirks.jsonl"


def fleet(*args):
    return subprocess.run([sys.executable, "-m", "fleet_cli", *args], capture_output=True,
                          text=True, timeout=60)


def test_validate_summary_and_details():
    out = fleet("validate", str(QUIRKS), "--details")
    assert out.returncode == 1, out.stderr
    assert "records skipped" in out.stdout and "violations UE_robot" in out.stdout
    assert "every-violation step 1" in out.stdout


def test_validate_clean_file_exits_zero(tmp_path):
    good = tmp_path / "good.jsonl"
    good.write_text(QUIRKS.read_text().splitlines()[0] + "\n")
    assert fleet("validate", str(good)).returncode == 0


def test_validate_bad_input_is_one_line_and_exit_2(tmp_path):
    out = fleet("validate", str(tmp_path / "missing.jsonl"))
    assert out.returncode == 2 and out.stderr.strip().count("\n") == 0
    assert "no such file" in out.stderr
    strict = fleet("validate", str(QUIRKS), "--strict")
    assert strict.returncode == 2 and "line 8" in strict.stderr
