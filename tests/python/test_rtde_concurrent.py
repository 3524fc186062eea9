"""Several third-party sessions at once, and beside a `pintwin run --backend rtde` session."""

import json
import subprocess
import time

import rtde_io
import rtde_receive


def test_three_interfaces_at_once(serve_rtde):
    a = rtde_receive.RTDEReceiveInterface(serve_rtde, 125.0)
    b = rtde_receive.RTDEReceiveInterface(serve_rtde, 50.0)
    io = rtde_io.RTDEIOInterface(serve_rtde)
    try:
        ta, tb = a.getTimestamp(), b.getTimestamp()
        assert io.setStandardDigitalOut(5, True)
        time.sleep(0.3)
        assert a.getTimestamp() > ta + 0.1
        assert b.getTimestamp() > tb + 0.1
        assert a.getDigitalOutState(5) and b.getDigitalOutState(5)
    finally:
        io.disconnect()
        b.disconnect()
        a.disconnect()


def test_receive_and_io_beside_a_pintwin_run(serve_rtde, pintwin_bin, root, tmp_path):
    r = rtde_receive.RTDEReceiveInterface(serve_rtde, 125.0)
    io = rtde_io.RTDEIOInterface(serve_rtde)
    report = tmp_path / "run.json"
    try:
        run = subprocess.Popen(
            [
                pintwin_bin,
                "run",
                str(root / "scenarios" / "bent-pin.toml"),
                "--backend",
                "rtde",
                "--host",
                serve_rtde,
                "--json",
                str(report),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        moved = False
        q0 = r.getActualQ()
        while run.poll() is None:
            assert io.setStandardDigitalOut(2, not r.getDigitalOutState(2))
            moved |= max(abs(a - b) for a, b in zip(r.getActualQ(), q0)) > 1e-3
            time.sleep(0.05)
        assert run.returncode == 0, run.stderr.read()
        assert moved, "the run's motion never showed in the receive interface"
        assert json.loads(report.read_text())["success"] is True
        assert r.isConnected()
    finally:
        io.disconnect()
        r.disconnect()
