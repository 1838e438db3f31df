"""The hydrofoil as a registered vehicle: its parser, its run, its time-rescaling, its panels.

The foil's symmetry: in an ideal fluid its equations are homogeneous of degree one in the rates,
and the camber law has the single time scale ``1/kp``, so ``speed ~ kp`` exactly when every time
interval of the numerics is stretched with it (:func:`~headway.simulation.foil.rescale_time`).
"""
from __future__ import annotations

from ..io.common import with_constant_gain
from ..io.foil_motion_scenario import parse_foil_or_motion, run_prescribed_motion
from ..registry import Vehicle, register
from ..simulation.continuation import join
from ..simulation.foil import rescale_time, simulate_foil
from ..simulation.foil_checkpoint import CHECKPOINT_VARIABLES, checkpoint_from_dataset
from ..simulation.prescribed_motion import VARIABLE_UNITS as MOTION_VARIABLE_UNITS
from ..simulation.prescribed_motion import FoilMotion
from ..simulation.result import Result

__all__ = ["FOIL", "VARIABLES", "UNITS_NOTE"]

UNITS_NOTE = ("nondimensional: L length in units of the circle radius r_c (of the Joukowski parameter a for "
              "family fixed-a), T the model's time unit, M the mass unit of the density rho (M/L^2, fluid and "
              "body, per unit span); rad angles, counter-clockwise from the lab x axis; 1 dimensionless")

#: ``(long_name, units)`` of every output variable of a foil run: time series, final wake, wake
#: history, release and removal logs (simulate_foil, and its drag outputs).
VARIABLES = {
    "t": ("time", "T"),
    "x": ("lab x position of the foil's centroid", "L"),
    "y": ("lab y position of the foil's centroid", "L"),
    "theta": ("heading of the body X axis (trailing to leading edge), counter-clockwise from the lab x axis",
              "rad"),
    "theta_desired": ("heading setpoint (NaN without feedback)", "rad"),
    "kp": ("gain of the camber law ds/dt = kp (theta - theta_desired) (NaN without feedback)", "L/(T rad)"),
    "camber": ("camber s", "L"),
    "camber_rate": ("camber rate ds/dt", "L/T"),
    "u": ("velocity of the body origin Z = 0 along the body X axis", "L/T"),
    "v": ("velocity of the body origin Z = 0 along the body Y axis", "L/T"),
    "omega": ("heading rate", "rad/T"),
    "speed": ("lab speed of the foil's centroid", "L/T"),
    "origin_x": ("lab x position of the body origin Z = 0", "L"),
    "origin_y": ("lab y position of the body origin Z = 0", "L"),
    "n_vortices": ("number of vortices in the wake", "1"),
    "n_removed": ("number of vortices removed or merged so far", "1"),
    "circulation_total": ("circulation around body and wake (0 by Kelvin's theorem)", "L^2/T"),
    "bound_circulation": ("circulation bound to the body", "L^2/T"),
    "impulse_x": ("lab x linear impulse of body and fluid, recomputed from the flow", "M L/T"),
    "impulse_y": ("lab y linear impulse of body and fluid, recomputed from the flow", "M L/T"),
    "angular_impulse": ("angular impulse about the lab origin, recomputed from the flow", "M L^2/T"),
    "kutta_residual": ("Kutta condition residual just after the latest release (NaN before the first)", "L/T"),
    "energy": ("kinetic energy of body and fluid (NaN once vortices exist, unless numerics.energy_budget: "
               "then renormalised, finite at all times)", "M L^2/T^2"),
    "shape_power": ("power the internal actuator delivers to change the shape", "M L^2/T^3"),
    "shape_work": ("work of the internal actuator since the start", "M L^2/T^2"),
    "release_energy": ("energy change at releases, removals and amalgamation since the start", "M L^2/T^2"),
    "impulsive_work": ("energy change at jumps of the camber rate since the start", "M L^2/T^2"),
    "viscous_power": ("rate of change of the energy by the diffusion of the viscous cores (<= 0)", "M L^2/T^3"),
    "viscous_work": ("energy change by the diffusion of the viscous cores since the start (<= 0)", "M L^2/T^2"),
    "energy_residual": ("energy - energy[0] - shape_work - release_energy - impulsive_work - viscous_work: the "
                        "integrator's "
                        "energy error", "M L^2/T^2"),
    "n_amalgamated": ("number of vortices amalgamated so far", "1"),
    "heading_error_integral": ("integral of the heading error theta - theta_desired", "rad T"),
    "waypoint_index": ("index of the waypoint steered to", "1"),
    "speed_reference": ("speed requested of the gait's speed loop", "L/T"),
    "speed_measured": ("the speed loop's measured speed: net distance of the centroid over the last window "
                       "divided by it (NaN until a window has passed)", "L/T"),
    "gait_frequency": ("frequency of the gait's heading wave, adapted by the speed loop", "rad/T"),
    "cross_track_error": ("signed distance of the centroid from the current leg, positive to the left", "L"),
    "drag_force_x": ("lab x drag force on the body, at its centroid", "M L/T^2"),
    "drag_force_y": ("lab y drag force on the body, at its centroid", "M L/T^2"),
    "drag_moment": ("drag moment about the centroid", "M L^2/T^2"),
    "drag_power": ("power of the drag (<= 0)", "M L^2/T^3"),
    "drag_work": ("work done on the body by the drag since the start (<= 0)", "M L^2/T^2"),
    "total_impulse_x": ("lab x linear impulse used by the velocity solve, integrated from dP/dt = F", "M L/T"),
    "total_impulse_y": ("lab y linear impulse used by the velocity solve, integrated from dP/dt = F", "M L/T"),
    "total_angular_impulse": ("angular impulse about the lab origin used by the velocity solve, integrated "
                              "from dL/dt = M + Im(conj(z_c) F)", "M L^2/T"),
    "vortex_x": ("lab x position of each vortex of the final wake", "L"),
    "vortex_y": ("lab y position of each vortex of the final wake", "L"),
    "vortex_gamma": ("circulation of each vortex of the final wake, counter-clockwise positive", "L^2/T"),
    "vortex_id": ("birth index of each vortex of the final wake (0: the first shed)", "1"),
    "t_wake": ("time of each sample of the wake history", "T"),
    "wake_x": ("lab x position of each vortex of the wake history, one slot per vortex (NaN: not in the "
               "wake at that time)", "L"),
    "wake_y": ("lab y position of each vortex of the wake history, one slot per vortex (NaN: not in the "
               "wake at that time)", "L"),
    "wake_gamma": ("circulation of each vortex of the wake history, one slot per vortex (NaN: not in the "
                   "wake at that time)", "L^2/T"),
    "wake_id": ("birth index of the vortex in each slot of the wake history (fill: not in the wake at that "
                "time)", "1"),
    "wake_vortex_id": ("birth index of the vortex whose track a slot of the wake history holds", "1"),
    "wake_birth_t": ("release time of the vortex of each slot of the wake history (NaN: released before "
                     "a continued run began)", "T"),
    "shed_id": ("birth index of each released vortex", "1"),
    "shed_t": ("time of each vortex release", "T"),
    "shed_gamma": ("circulation of each released vortex", "L^2/T"),
    "shed_residual": ("Kutta condition residual just after each release", "L/T"),
    "removed_t": ("time of each vortex removal or merger", "T"),
    "removed_gamma": ("circulation of each removed vortex", "L^2/T"),
    "removed_id": ("birth index of each removed vortex", "1"),
    **CHECKPOINT_VARIABLES,
    **MOTION_VARIABLE_UNITS,  # the loads of a run in prescribed motion (simulation.prescribed_motion)
}


def run(scenario, progress=None):
    """Simulate a validated foil scenario (in prescribed motion when its control is a FoilMotion)."""
    if isinstance(scenario.control, FoilMotion):
        return run_prescribed_motion(scenario, progress)
    return simulate_foil(scenario.vehicle, scenario.initial, scenario.control, scenario.shedding,
                         scenario.simulation, progress=progress)


#: Attributes of a file that must equal the scenario's for a run to be continued exactly: the
#: grid of steps, releases and samples, and the shedding.
_SAME_GRID = (("dt", "simulation.dt"), ("output_dt", "simulation.output_dt"),
              ("wake_output_dt", "simulation.wake_output_dt"), ("shedding_interval", "shedding.interval"),
              ("placement", "shedding.placement"), ("integrator", "simulation.integrator"),
              ("law", "control.law"))


def resume(scenario, dataset, progress=None):
    """Continue the foil run a file holds, from its checkpoint to the scenario's ``t_final``.

    The scenario must be the file's, except for the end time and the limits (``max_speed``,
    ``max_vortices``): same time step, output and wake sampling, shedding interval and
    placement, integrator and law (``ValueError`` naming the first that differs). The result is
    the whole run (:func:`~headway.simulation.foil_checkpoint.join`).
    """
    if isinstance(scenario.control, FoilMotion):
        raise ValueError("a run in prescribed motion is not continued from its file: it is cheap to rerun (--from)")
    before = Result.from_xarray(dataset)
    if scenario.speed is not None or before.attrs.get("time_rescaled_by") is not None:
        raise ValueError("the file holds a run mapped from a reference run (a speed request): it has no "
                         "integration to continue; run the scenario with the gain it found (attribute kp)")
    cp = checkpoint_from_dataset(dataset)
    num, sh = scenario.simulation, scenario.shedding
    wake_dt = 10 * num.output_dt if num.wake_output_dt is None else num.wake_output_dt
    now = {"dt": num.dt, "output_dt": num.output_dt, "wake_output_dt": wake_dt,
           "shedding_interval": num.dt if sh.interval is None else sh.interval, "placement": sh.placement,
           "integrator": num.integrator, "law": scenario.control.name}
    for key, dotted in _SAME_GRID:
        was = before.attrs.get(key)
        if was is not None and (was != now[key] if isinstance(was, str) else
                                abs(float(was) - float(now[key])) > 1e-12 * max(1.0, abs(float(was)))):
            raise ValueError(f"{dotted} = {now[key]!r} differs from the file's {was!r}: a run continues only on "
                             "its own grid")
    if not num.t_final > cp.t + 0.5 * num.dt:
        raise ValueError(f"simulation.t_final = {num.t_final:g} is not after the file's last sample "
                         f"(t = {cp.t:g}): nothing to continue (raise t_final to extend a completed run)")
    after = simulate_foil(scenario.vehicle, cp, scenario.control, sh, num, progress=progress)
    return join(before, after)


FOIL = register(Vehicle(
    kind="foil",
    parse=parse_foil_or_motion,
    run=run,
    speed_exponent=1.0,
    kp_ref=12.0,
    with_gain=with_constant_gain,
    rescale=rescale_time,
    reference_scenario="foil-fig2",
    panels=(("theta", "heading θ (rad)"), ("speed", "centroid speed"), ("camber", "camber")),
    internal_variable="camber",
    rest_velocities=("u", "v", "omega"),
    variables=VARIABLES,
    units_note=UNITS_NOTE,
    fill_values={"wake_id": -1},
    resume=resume,
))
