"""Reference values of the ECAC Doc 32 / NORAH2 hemisphere method from phonometry.

Produced once, not run by CI. The command that made reference.json (from the repository
root; phonometry 3.3.0 needs Python >= 3.13):

    python3.13 -m venv /tmp/phvenv && /tmp/phvenv/bin/pip install phonometry==3.3.0
    /tmp/phvenv/bin/python tests/data/doc32/make_reference.py > tests/data/doc32/reference.json

phonometry (PyPI, module phonometry.aircraft.rotorcraft_noise; J. M. Requena-Plens, 2026) is
a clean-room implementation of the NORAH2 modelling guidance (EASA.2020.FC.06 SC01.D1.5d)
validated against the NORAH2 reference implementation. The atmosphere is 24.916 degC, where
hemiprint's speed of sound sqrt(1.4 * 287.053 * T) equals Doc 32's fixed 346.1 m/s, 70 %
relative humidity, 101.325 kPa.
"""

import json
import math
import sys

import numpy as np
import phonometry
from phonometry.aircraft import rotorcraft_noise as rn

TEMPERATURE_C = 346.1**2 / (1.4 * 287.053) - 273.15
HUMIDITY_PCT = 70.0
PRESSURE_KPA = 101.325
# Exact base-10 mid-band frequencies of the 24 bands 50 Hz - 10 kHz (IEC 61260-1).
BAND_INDICES = list(range(17, 41))
FREQUENCIES = np.array([1000.0 * 10.0 ** ((k - 30) / 10.0) for k in BAND_INDICES])

# A synthetic hemisphere on the 10 deg grid: smooth in direction, a rearward-upper gap.
AZIMUTH = np.arange(-90.0, 91.0, 10.0)
POLAR = np.arange(0.0, 181.0, 10.0)


def synthetic_levels(shift_db):
    levels = np.empty((AZIMUTH.size, POLAR.size, FREQUENCIES.size))
    for a, phi in enumerate(AZIMUTH):
        for p, theta in enumerate(POLAR):
            for b, f in enumerate(FREQUENCIES):
                levels[a, p, b] = (
                    shift_db
                    + 95.0
                    - 8.0 * math.log10(f / 100.0) ** 2
                    + 4.0 * math.cos(math.radians(theta - 60.0))
                    + 2.0 * math.sin(math.radians(phi)) * math.log10(f / 50.0)
                )
    gap = (POLAR[None, :] >= 150.0) & (np.abs(AZIMUTH)[:, None] >= 60.0)
    levels[np.broadcast_to(gap[:, :, None], levels.shape)] = np.nan
    # One whole band missing at the grid's port edge only.
    levels[0, :, 3] = np.nan
    return levels


def main():
    out = {
        "provenance": {
            "program": "phonometry",
            "version": phonometry.__version__,
            "module": "phonometry.aircraft.rotorcraft_noise",
            "python": sys.version.split()[0],
            "script": "tests/data/doc32/make_reference.py",
        },
        "atmosphere": {
            "temperature_c": TEMPERATURE_C,
            "relative_humidity_pct": HUMIDITY_PCT,
            "pressure_kpa": PRESSURE_KPA,
        },
        "band_indices": BAND_INDICES,
        "frequencies_hz": FREQUENCIES.tolist(),
    }

    # Flight-condition weights (Eq. 3-10) on conditions with no four on a circle.
    conditions = [(20.0, 0.0), (35.0, -3.5), (45.0, -6.0), (60.0, 0.0), (30.0, -9.0),
                  (50.0, 4.0), (70.0, 2.0), (40.0, -12.0), (55.0, -10.0)]
    queries = [(30.0, -2.0), (42.0, -5.0), (50.0, -8.0), (65.0, 1.4), (25.0, -1.0),
               (45.0, -6.0), (90.0, 0.0), (40.0, -20.0), (52.0, 1.5), (38.0, -9.5)]
    v = [c[0] for c in conditions]
    g = [c[1] for c in conditions]
    out["conditions"] = conditions
    out["condition_weights"] = [
        {"query": q, "weights": rn.flight_condition_weights(v, g, q[0], q[1])}
        for q in queries
    ]

    # Hemisphere gap fill and lookup (Eq. 13-15).
    levels = synthetic_levels(0.0)
    out["hemisphere"] = {
        "azimuth_deg": AZIMUTH.tolist(),
        "polar_deg": POLAR.tolist(),
        "levels_db": [None if not np.isfinite(x) else float(x) for x in levels.ravel()],
    }
    hemi = rn.RotorcraftHemisphere(FREQUENCIES, AZIMUTH, POLAR, levels)
    directions = [(0.0, 90.0), (13.0, 47.0), (-37.5, 122.0), (75.0, 165.0), (-88.0, 171.0),
                  (-90.0, 5.0), (64.0, 151.0), (-5.0, 178.0), (120.0, 30.0), (-3.3, 0.0),
                  (89.0, 95.5), (-61.0, 149.0)]
    out["lookups"] = [
        {"azimuth_deg": a, "polar_deg": p,
         "levels_db": [None if not np.isfinite(x) else float(x)
                       for x in rn.hemisphere_source_level(hemi, a, p)]}
        for a, p in directions
    ]

    # Propagation terms (Eq. 24-35) for 24 geometries.
    geometries = []
    for hs in (30.0, 150.0, 400.0):
        for dp in (0.0, 120.0, 600.0, 1800.0):
            for hr, ground in ((1.2, "D"), (4.0, "G")):
                geometries.append((hs, dp, hr, ground))
    terms = []
    for hs, dp, hr, ground in geometries:
        r = math.hypot(dp, hs - hr)
        terms.append({
            "source_height_m": hs,
            "horizontal_distance_m": dp,
            "receiver_height_m": hr,
            "ground_class": ground,
            "flow_resistivity_pa_s_m2": rn._resolve_flow_resistivity(ground),
            "distance_m": r,
            "spreading_db": rn.spherical_spreading_adjustment(r),
            "absorption_db": rn.atmospheric_adjustment(
                FREQUENCIES, r, temperature=TEMPERATURE_C,
                relative_humidity=HUMIDITY_PCT, pressure=PRESSURE_KPA).tolist(),
            "ground_db": rn._ground_effect(
                FREQUENCIES, hs, hr, np.asarray([dp]),
                rn._resolve_flow_resistivity(ground))[0].tolist(),
        })
    out["propagation"] = terms

    # One event: a straight level flyover at 40 m/s, 150 m above ground, towards east,
    # over a receiver 1.2 m above class D ground, 100 m to the side of the track; the
    # hemisphere above, one condition. Emission step 0.5 s.
    times = np.arange(0.0, 60.0 + 1e-9, 0.5)
    positions = np.column_stack([-1200.0 + 40.0 * times, np.zeros_like(times),
                                 np.full_like(times, 150.0)])
    event = rn.rotorcraft_event_level(
        [hemi], [40.0], [0.0], times, positions, (0.0, -100.0), receiver_height=1.2,
        flow_resistivity="D", temperature=TEMPERATURE_C, relative_humidity=HUMIDITY_PCT,
        pressure=PRESSURE_KPA)
    out["event"] = {
        "airspeed_m_s": 40.0,
        "height_m": 150.0,
        "start_x_m": -1200.0,
        "receiver_xy_m": [0.0, -100.0],
        "receiver_height_m": 1.2,
        "ground_class": "D",
        "emission_times_s": times.tolist(),
        "reception_times_s": event.times.tolist(),
        "azimuth_deg": event.azimuth.tolist(),
        "polar_deg": event.polar.tolist(),
        "la_db": event.a_levels.tolist(),
        "la_max_db": event.la_max,
        "sel_db": event.sel,
    }
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
