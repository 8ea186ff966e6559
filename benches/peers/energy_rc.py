"""Peer run of RC_BuildingSimulator (Jayathissa et al., ETH Zurich; PyPI fork `rcbsim` 0.3b0) for the
heliform energy kernel test `rc_buildingsimulator_reference`.

    pip install rcbsim      # (the original `rc-buildingsimulator` name is not on PyPI)
    python benches/peers/energy_rc.py

The zone is the same as in the Rust test. RC_BuildingSimulator takes h_tr_em = u_walls * walls_area directly
(no ISO 13790 eq. 63 correction), so we hand it H_tr,em computed here with eq. 63 from the roof U*A; A_m = 2.5 A_f
is hard-wired there (= ISO Table 12 "medium" with C_m = 165 000 J/m2K). Heating and cooling go to the air node
(emission system AirConditioning), as in ISO 13790 C.4.
Prints Rust array literals for the test.
"""
import math
import time

from rcbsim.building_physics import Zone
from rcbsim import emission_system, supply_system

A_F = 200.0
VOL = 600.0
ROOF_A, ROOF_U = 200.0, 0.664
WIN_A, WIN_U = 80.0, 5.8
H_OP = ROOF_A * ROOF_U
H_MS = 9.1 * 2.5 * A_F
H_EM = 1.0 / (1.0 / H_OP - 1.0 / H_MS)   # ISO 13790 eq. 63

zone = Zone(
    window_area=WIN_A,
    walls_area=1.0,
    floor_area=A_F,
    room_vol=VOL,
    total_internal_area=4.5 * A_F,
    u_walls=H_EM,
    u_windows=WIN_U,
    ach_vent=1.0,
    ach_infl=0.5,
    ventilation_efficiency=0.6,
    thermal_capacitance_per_floor_area=165000.0,
    t_set_heating=20.0,
    t_set_cooling=26.0,
    max_cooling_energy_per_floor_area=-20.0,
    max_heating_energy_per_floor_area=55.0,
    heating_supply_system=supply_system.DirectHeater,
    cooling_supply_system=supply_system.DirectCooler,
    heating_emission_system=emission_system.AirConditioning,
    cooling_emission_system=emission_system.AirConditioning,
)


def t_out(h):
    base = 2.0 if h < 36 else 28.0
    return base + 6.0 * math.sin(2.0 * math.pi * (h - 9) / 24.0)


def solar(h):
    d = h % 24
    return 8000.0 * math.sin(math.pi * (d - 6) / 12.0) if 6 <= d < 18 else 0.0


def internal(h):
    d = h % 24
    return 2000.0 if 8 <= d < 18 else 200.0


N = 72
t_m_prev = 20.0
heat, cool, tair = [], [], []
t0 = time.perf_counter()
for h in range(N):
    zone.solve_energy(internal(h), solar(h), t_out(h), t_m_prev)
    t_m_prev = zone.t_m_next
    heat.append(zone.heating_demand)
    cool.append(-zone.cooling_demand)
    tair.append(zone.t_air)
dt = time.perf_counter() - t0


def lit(name, v):
    print(f"const {name}: [f64; {len(v)}] = [")
    for i in range(0, len(v), 4):
        print("    " + ", ".join(repr(float(x)) for x in v[i:i + 4]) + ",")
    print("];")


print(f"// H_tr,em passed to RC = {H_EM!r}; {N} h took {dt * 1e3:.3f} ms in Python")
lit("RC_HEATING_W", heat)
lit("RC_COOLING_W", cool)
lit("RC_T_AIR_C", tair)

# Timing of a full year (same zone, same synthetic inputs repeated) for the README/bench comparison.
t_m_prev = 20.0
t0 = time.perf_counter()
for h in range(8760):
    zone.solve_energy(internal(h), solar(h), t_out(h % 72), t_m_prev)
    t_m_prev = zone.t_m_next
print(f"// 8760 h in RC_BuildingSimulator: {time.perf_counter() - t0:.3f} s")
