"""Independent reference for the radiation kernel tests: annual plane-of-array irradiation
from pvlib's Perez (1990) transposition model for the test weather file.

Run:  python3 benches/peers/radiation_pvlib.py [path/to/epw]
(pvlib 0.16.1 was used for the numbers in src/kernels/analysis/radiation/tests.rs.)

Timestamps: the PVGIS EPW is in UTC (see /work/shared/weather/README.md); row k (0-based) covers
[k, k+1) h UTC of a non-leap year, so the sun is evaluated at the interval mid-point k + 0.5 h.
The EPW columns are read directly (GHI, DNI, DHI = fields 14, 15, 16, 1-based) to avoid the
file's wrong UTC+1 time zone.  Albedo 0.2, isotropic ground (pvlib get_ground_diffuse).
"""
import sys
import numpy as np
import pandas as pd
import pvlib

path = sys.argv[1] if len(sys.argv) > 1 else "/work/shared/weather/tmy_45.000_8.000_2005_2023.epw"
rows = [l.split(",") for l in open(path).read().splitlines()[8:] if l.strip()]
ghi = np.array([float(r[13]) for r in rows])
dni = np.array([float(r[14]) for r in rows])
dhi = np.array([float(r[15]) for r in rows])
times = pd.date_range("2005-01-01 00:30", periods=len(rows), freq="h", tz="UTC")
lat, lon, alt = 45.0, 8.0, 250.0
sp = pvlib.solarposition.get_solarposition(times, lat, lon, altitude=alt)
dni_extra = pvlib.irradiance.get_extra_radiation(times)
am = pvlib.atmosphere.get_relative_airmass(sp["apparent_zenith"])
print(f"sums kWh/m2: GHI {ghi.sum()/1000:.1f} DNI {dni.sum()/1000:.1f} DHI {dhi.sum()/1000:.1f}")
up = sp["apparent_elevation"].values > 0
print(f"DNI with sun below horizon (SPA apparent): {dni[~up].sum()/1000:.2f} kWh/m2")
for name, tilt, az in [("south vertical", 90, 180), ("30 deg tilt south", 30, 180), ("east vertical", 90, 90)]:
    r = pvlib.irradiance.get_total_irradiance(
        tilt, az, sp["apparent_zenith"], sp["azimuth"], dni, ghi, dhi,
        dni_extra=dni_extra, airmass=am, albedo=0.2, model="perez")
    r = r.fillna(0.0)
    # only count beam when the sun is up (pvlib's beam_component does not check elevation)
    beam = np.where(up, r["poa_direct"].values, 0.0)
    tot = beam + r["poa_sky_diffuse"].values + r["poa_ground_diffuse"].values
    print(f"{name}: POA {tot.sum()/1000:.1f} kWh/m2 (beam {beam.sum()/1000:.1f}, "
          f"sky diffuse {r['poa_sky_diffuse'].sum()/1000:.1f}, ground {r['poa_ground_diffuse'].sum()/1000:.1f})")

# Monthly sums on the four vertical orientations: the reference for the hourly wall series
# (kernels::radiation::hourly_irradiance and Radiation's `wall_irradiance_w_m2`).
month = times.month.values
for name, az in [("north", 0), ("east", 90), ("south", 180), ("west", 270)]:
    r = pvlib.irradiance.get_total_irradiance(
        90, az, sp["apparent_zenith"], sp["azimuth"], dni, ghi, dhi,
        dni_extra=dni_extra, airmass=am, albedo=0.2, model="perez").fillna(0.0)
    tot = np.where(up, r["poa_direct"].values, 0.0) + r["poa_sky_diffuse"].values + r["poa_ground_diffuse"].values
    monthly = [tot[month == m].sum() / 1000 for m in range(1, 13)]
    print(f"{name} vertical monthly kWh/m2: " + ", ".join(f"{v:.1f}" for v in monthly)
          + f"; year {tot.sum()/1000:.1f}")
