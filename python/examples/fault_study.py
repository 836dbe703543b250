# %% [markdown]
# # A fault study: what a failed pump and a lost torque motor cost the tracking
#
# The flight configuration on its FLCU follows a 1 Hz, 1° pitch sine. We run it healthy,
# with pump A failing at 0.5 s (the selector valve hands the tilt actuator to pump B), and
# with two of the tilt servovalve's three torque motors lost at 0.5 s, and compare the
# tracking error and the supply pressures. At this demand one pump carries both actuators
# through the selector valve (the pressure holds at 3200 psi): the failed pump costs
# nothing, while a third of the servovalve's drive slows the spool and the error grows. Run it as a script (`python fault_study.py
# OUT.png`) or cell by cell in a notebook.

# %%
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import tvc

CASES = {
    "healthy": [],
    "pump A fails at 0.5 s": ["arm pump a fail at 0.5"],
    "2 tilt torque motors lost at 0.5 s": ["arm tm tilt 1 at 0.5"],
}


def study(faults, seconds=3.0):
    s = tvc.Session(config="flight", controller="flcu")
    s.execute("sine pitch 1 1")
    for line in faults:
        s.execute(line)
    s.run(seconds)
    return s.telemetry()


# %%
runs = {name: study(faults) for name, faults in CASES.items()}

print(f"{'case':<36} {'peak error after 1 s (deg)':>27} {'min tilt Ps (psi)':>18}")
for name, t in runs.items():
    late = t["t_s"] >= 1.0
    err = np.abs(t["pitch_cmd_deg"] - t["pitch_deg"])[late].max()
    print(f"{name:<36} {err:>27.4f} {t['tilt_ps_psi'][late].min():>18.1f}")

# %%
fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
first = next(iter(runs.values()))
ax1.plot(first["t_s"], first["pitch_cmd_deg"], "k--", lw=1, label="command")
for k, (name, t) in enumerate(runs.items()):
    # The healthy run drawn wide and pale: a fault that costs nothing lies on it.
    style = {"lw": 4, "alpha": 0.35} if k == 0 else {"lw": 1.5}
    ax1.plot(t["t_s"], t["pitch_deg"], label=name, **style)
    ax2.plot(t["t_s"], t["pitch_cmd_deg"] - t["pitch_deg"], label=name, **style)
    ax3.plot(t["t_s"], t["tilt_xsv_in"], label=name, **style)
ax1.set_ylabel("pitch (deg)")
ax2.set_ylabel("pitch error (deg)")
ax3.set_ylabel("tilt spool (in)")
ax3.set_xlabel("time (s)")
for ax in (ax1, ax2, ax3):
    ax.grid(alpha=0.3)
    ax.axvline(0.5, color="grey", lw=0.8)
ax1.legend(loc="lower left", fontsize=8)
fig.suptitle("Flight, FLCU, 1° 1 Hz pitch sine: faults at 0.5 s")
fig.tight_layout()
out = sys.argv[1] if len(sys.argv) > 1 else "fault-study.png"
fig.savefig(out, dpi=100)
print(f"wrote {out}")
