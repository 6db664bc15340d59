"""lotus.read_oem: the strict CCSDS OEM reader of studies/oem/ from Python, on the file that
`lotus propagate --oem` writes (checked against the command's own JSON)."""
import json
import subprocess

import numpy as np
import pytest

import lotus


def test_read_oem_of_propagate(lotus_bin, out_dir):
    path = out_dir / "propagate.oem"
    run = subprocess.run([lotus_bin, "propagate", "--forces", "two-body", "--duration-s", "3000", "--json",
                          "--oem", str(path)], capture_output=True, text=True, check=True)
    j = json.loads(run.stdout)
    m = lotus.read_oem(str(path))
    assert m["version"] == "3.0" and m["originator"] == "lotus"
    (seg,) = m["segments"]
    assert seg["ref_frame"] == "GCRF" and seg["time_system"] == "UTC" and seg["center_name"] == "EARTH"
    n = j["oem"]["lines"]
    assert seg["r_km"].shape == (n, 3) and seg["v_km_s"].shape == (n, 3) and seg["t_tt_s"].shape == (n,)
    assert seg["a_km_s2"] is None
    # The last line is the printed final state (10 decimals of km, 13 of km/s) at 3000 s.
    np.testing.assert_allclose(seg["r_km"][-1], j["r_km"], rtol=0, atol=1e-10)
    np.testing.assert_allclose(seg["v_km_s"][-1], j["v_km_s"], rtol=0, atol=1e-13)
    assert seg["t_tt_s"][-1] - seg["t_tt_s"][0] == pytest.approx(3000.0, abs=1e-6)
    assert seg["epoch_utc"][0] == "2022-01-20T06:15:00.000000"  # the default epoch


def test_read_oem_names_the_line_of_an_error(out_dir):
    bad = out_dir / "bad.oem"
    bad.write_text("CCSDS_OEM_VERS = 3.0\nCREATION_DATE = 2026-01-01T00:00:00\nORIGINATOR = test\n"
                   "META_START\nOBJECT_NAME = a\nOBJECT_ID = a\nCENTER_NAME = EARTH\nREF_FRAME = GCRF\n"
                   "TIME_SYSTEM = UTC\nSTART_TIME = 2026-01-01T00:00:00\nSTOP_TIME = 2026-01-01T00:01:00\n"
                   "2026-01-01T00:00:00 7000 0 0 0 7.5 0\n")
    with pytest.raises(ValueError, match=r"bad\.oem:12: META_STOP"):
        lotus.read_oem(str(bad))
