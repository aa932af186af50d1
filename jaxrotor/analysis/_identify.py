r"""Gradient-based fault identification: which blade carries which fault, where and how
large, from measured signals, by least squares through the differentiable aeroelastic
simulation.

The problem. A measured record (an ``xarray.Dataset`` or netCDF file with OpenFAST channel
names, as ``jaxrotor simulate`` writes it) of some signals $y_k(t_i)$ (rotor speed, tip
deflections, generator power, ...) with sensor noise of standard deviation $\sigma_k$, and
the case it was recorded in (wind, pitch, turbine: the file's attributes, where
``simulate`` stores them, or arguments). The fault is described by non-negative
parameters $x_{b,e}$ on every blade $b$ and element $e$ (:class:`FaultModel`: for ice the
added mass over the element's own, ``mass_factor - 1``; for a stiffness loss $-\ln(1 -
\text{fraction})$), so that the discrete choice of blade and element comes from continuous
parameters. The forward model runs the case intact up to the fault's onset (once), then
with the fault; the residual

$$ r = \left[\frac{\hat y_k(t_i; x) - y_k(t_i)}{\sigma_k}\right]_{i,k} \oplus
\left[\sqrt{\lambda}\,\theta_{b,e}\right]_{b,e}, \qquad x_{b,e} = \theta_{b,e}^2 $$

is minimised by Levenberg-Marquardt (Marquardt's diagonal scaling, Nielsen's damping
update) with exact derivatives: forward mode through ``diffrax`` (``jax.jvp``, all
tangents in one solve), since the residual is 10-40 times longer than the parameter vector
and reverse mode needs one solve per residual (``benchmarks/bench_identify.py`` has the
measured costs). The iteration is written out in Python around one compiled
residual-and-Jacobian solve, so that one compilation (20-60 s) serves the localisation,
every refinement and the Fisher information; ``optimistix.LevenbergMarquardt`` compiles
its loop around its own linearisation, and the Fisher information would need a third.
The squared parametrisation keeps $x \ge 0$, and the ridge on $\theta$ is the
$L_1$ penalty $\lambda \sum x_{b,e}$ on the fault: few elements carry it.

Stages: (1) localisation: all $B m$ parameters with the sparsity penalty, from a small
uniform start; its candidate is the element with the largest contribution
$\lVert J_{:,be}\, x_{be} \rVert$ on the blade whose parameters explain most of the
signal change; the first Jacobian also screens every element alone in the linearised
problem (the first step of matching pursuit: the cost reduction
$(J_i^\top r_0)^2 / \lVert J_i \rVert^2$ of a non-negative $x_i$), and its
:data:`N_SCREENED` best are candidates too; (2) refinement: the magnitude alone on each
candidate, then on the neighbours of the best until it beats both, without penalty; the
lowest cost gives blade, element and magnitude. (With a few seconds of signal the
localisation alone can spread the fault over the blade and a spurious element at a cost
close to the true one; the screening finds the element.) (3) With a ``refine_window``
longer than the ``window`` (10 minutes of turbulent data), the located fault's magnitude
and the wind are refined once more over it, each solve carrying only their tangents and
those of the Fisher information's neighbours (3-4, not every element's), and the bounds
are that window's; there the fault walks to a neighbouring element while that lowers the
long window's cost (:func:`_walked_to_neighbour`), and the blade's other elements are
screened once more at that fit
(:func:`_rescreened`: one solve with the blade's tangents, the linearised move of the
mass to each element, the best refined and taken where it lowers the long window's cost
by :data:`RESCREEN_COST_DROP` under one noise model): with the field unknown, 60 s had
located a mass at element 7 on element 14 with 19 % of its moment, and 600 s found 7.
An identification whose final cost is not consistent with the noise (above $4 \cdot \tfrac12 N + 5 \sqrt{N/2}$, $N$ the
number of fitted samples), or whose solver did not converge, says so (``converged = False``).

Other kinds (:data:`_STRATEGIES`): a pitch offset is one signed parameter per blade (deg),
fitted on every blade together, then on the largest alone; a point mass is located by the
ice identification (mass spread over an element), then its mass and radius are refined.
With ``fit_wind`` the mean wind speed's shift (:class:`jaxrotor.wind.ShiftedWind`, within
:data:`MAX_WIND_SHIFT`) is one more parameter, free in every stage.

A turbulent field nobody knows (``inflow="estimated"``): the model runs on the record's
rotor-effective wind (:func:`jaxrotor.analysis.rotor_effective_wind`) under the case's
shear. What the disc average leaves out stays in the residual, coloured in time; each
signal's residual is then whitened by an autoregressive model of the intact model's
(:func:`whitening_filter`: the prediction-error method, Ljung 1999) and weighted by its
innovations, so that the cost is a likelihood and the bounds hold for the measured
residual; a fault must lower the intact model's cost by :data:`DETECTION_COST_DROP`. The
intact residual holds the fault's own 1P, which its filter would notch out: the final fits
re-estimate the filter on their own residual and fit again, up to
:data:`WHITENING_PASSES` times (the iterated prediction-error fit, Ljung 1999 ch. 10.1).
The disc-uniform wind also leaves a mismatch common to the three blades (the turbulent
field's own effect on their mean loads): a pitch offset is then fitted on every blade and
reported relative to the others' mean (:data:`RELATIVE_OFFSET_INFLOWS`), the common part
beside it.

Uncertainty: with $J$ the Jacobian of the noise-normalised residuals at the final
parameters, the Fisher information is $F = J^\top J$ and the Cramer-Rao bound of each
parameter $\sqrt{(F^{-1})_{ii}}$. Besides the bound of the magnitude alone, the bounds and
the eigen-decomposition of $F$ over the element and its two neighbours are reported: the
eigenvectors with small eigenvalues are the poorly determined combinations (with the rotor
speed alone, an added mass and its radius are confounded through their first moment).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945 (ch. 4.5-4.6: ice
      and stiffness faults and their signatures).
    - K. Levenberg, "A method for the solution of certain non-linear problems in least
      squares", Quarterly of Applied Mathematics 2(2), 164-168, 1944; D. W. Marquardt,
      "An algorithm for least-squares estimation of nonlinear parameters", Journal of the
      Society for Industrial and Applied Mathematics 11(2), 431-441, 1963.
    - S. M. Kay, "Fundamentals of Statistical Signal Processing: Estimation Theory",
      Prentice Hall, 1993, ch. 3 (the Cramer-Rao lower bound).
    - R. Tibshirani, "Regression shrinkage and selection via the lasso", Journal of the
      Royal Statistical Society B 58(1), 267-288, 1996 (the $L_1$ penalty).
"""

from __future__ import annotations

import dataclasses
import functools
import os
import time
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from .._settings import Setting, setting, settings_of
from ..errors import SimulationError
from ..system import Case, RotorSystem, simulate, system_from_case
from ..wind import PowerLawShear
from ._fault_models import AUTO_KINDS, FAULT_MODELS, IceModel
from ._forward import (MAX_STEPS_PER_SECOND, MAX_WIND_SHIFT, SINGLE_CPU_NOTE, IdentificationProblem,
                       model_signals, value_and_jacobian, wind_shift)
from ._least_squares import Fit, levenberg_marquardt
from ._record import (DEFAULT_SIGNALS, RPM_PER_RAD_S, case_from_attrs, measured_signals, noise_std_of, signal_names,
                      time_base)
from ._whitening import whiten, whitening_filter
from ._wind_estimate import rotor_effective_wind

# --- settings -----------------------------------------------------------------------------------
#: where the model's wind comes from (:class:`IdentifySettings` ``inflow``)
INFLOWS = ("record", "estimated")


@dataclasses.dataclass
class IdentifySettings:
    """The settings of an identification (``jaxrotor identify`` flags, :func:`identify`
    arguments), each declared once with :func:`jaxrotor._settings.setting`.

    Attributes:
        sources: where each value came from (setting name -> flag or argument), for messages.
    """

    fault: str = setting(str, "fault kind to identify (auto: ice, stiffness and pitch-offset, the lowest cost "
                              "wins; with --inflow estimated the lowest negative log-likelihood)", default="ice",
                         choices=(*FAULT_MODELS, "auto"), key="")
    signals: str = setting(str, "measured channels to fit, comma-separated OpenFAST names", default=",".join(
        DEFAULT_SIGNALS), metavar="NAMES", key="")
    noise_std: str | None = setting(str, "sensor noise standard deviation of each signal (one number for all, or "
                                         "one per signal, comma-separated; default: the record's noise_std attributes "
                                         "(simulate --noise), else typical sensors)",
                                    metavar="STD", key="")
    onset: float | None = setting(float, "time from which the fault is present (default: the file's fault_onset "
                                         "attribute, else the start of the run)", "s", minimum=0.0, key="")
    window: float = setting(float, "length of the signal fitted, from the onset (the localisation: blade and "
                                   "element)", "s", 10.0, minimum=0.0, exclusive_minimum=True, maximum=600.0, key="")
    refine_window: float | None = setting(
        float, "length of the signal the final refinement of the magnitude (and the wind) fits, from the onset: "
               "a long record (10 min of turbulent data) costs only the located fault's tangents (default: the "
               "window)", "s", minimum=0.0, exclusive_minimum=True, maximum=3600.0, key="")
    sample_rate: float = setting(float, "sampling rate of the fitted signals (the file's samples, decimated)",
                                 "Hz", 10.0, minimum=0.0, exclusive_minimum=True, maximum=1000.0, key="")
    sparsity: float = setting(float, "weight of the L1 penalty of the localisation stage per fitted sample "
                                     "(lambda = sparsity x samples)", "", 1e-3, minimum=0.0, maximum=1.0, key="")
    max_iterations: int = setting(int, "Levenberg-Marquardt iterations per stage", "", 20, minimum=1,
                                  maximum=1000, key="")
    fit_wind: bool = setting(bool, "identify the mean wind speed jointly with the fault (the record's wind as the "
                                   "start: an anemometer's bias, a nacelle-transfer error)", default=False, key="")
    inflow: str = setting(str, "the model's wind: the record's (its attributes: steady, shear, a turbulence seed or "
                               "file) or estimated from its RotSpeed, GenTq and BldPitch (the rotor-effective wind of "
                               "the torque balance, with the record's shear: a turbulent field nobody knows; the "
                               "mean wind is then fitted too, as --fit-wind)",
                          default="record", choices=INFLOWS, key="")
    sources: dict = dataclasses.field(default_factory=dict, repr=False, compare=False)

    def validate(self) -> IdentifySettings:
        """Check every setting.

        Returns:
            ``self``, canonical types.

        Raises:
            InputError: a value out of range (the message names the flag or argument).
        """
        for s in settings_of(IdentifySettings):
            setattr(self, s.name, s.check(getattr(self, s.name), self.sources.get(s.name, f"identify.{s.name}")))
        if self.inflow == "estimated":  # the fault biases the estimate (its own torque): the mean is fitted
            if "fit_wind" in self.sources and not self.fit_wind:
                raise check.InputError(f"{self.sources['fit_wind']}: an estimated inflow always fits the mean wind "
                                       f"({self.sources.get('inflow', 'identify.inflow')} estimated): the fault's own "
                                       "torque biases the estimate")
            self.fit_wind = True
        if self.refine_window is not None and self.refine_window < self.window:
            raise check.InputError(f"{self.sources.get('refine_window', 'identify.refine_window')}: the refinement's "
                                   f"window {self.refine_window:g} s must be at least the localisation's "
                                   f"window ({self.window:g} s)")
        return self


def identify_settings() -> tuple[Setting, ...]:
    """The declarations of every :class:`IdentifySettings` setting (the CLI's flags)."""
    return settings_of(IdentifySettings)


# --- the result -----------------------------------------------------------------------------------
@dataclasses.dataclass
class Identification:
    """The identified fault, how well it is determined, and what it cost.

    Attributes:
        fault: the fault kind (``"ice"``, ``"stiffness"``, ``"pitch-offset"``,
            ``"point-mass"``).
        blade: the blade, 1-based (like the CLI's ``--ice``).
        element: the element, 1-based from the root (a point mass: the element it is on;
            a pitch offset: None).
        magnitude_name: ``"mass_factor"`` (ice), ``"stiffness_fraction"``,
            ``"pitch_offset_deg"`` or ``"added_mass_kg"`` (point mass).
        magnitude: its value (the CLI's FACTOR or FRACTION).
        mass_factor: ice: the element's mass density times this (else None).
        added_mass_kg: ice: the added mass, kg (else None).
        stiffness_fraction: stiffness: the bending stiffness lost (else None).
        cost: final $\\tfrac12 \\lVert r \\rVert^2$ of the noise-normalised residuals.
        expected_cost: $\\tfrac12 N$, the cost the stated noise alone gives (N samples;
            with an estimated inflow, the whitened residual's innovations).
        iterations: Levenberg-Marquardt iterations, all stages.
        simulations: forward solves, each carrying the Jacobian's tangents, all stages
            and the Fisher information.
        jacobian_columns: tangents per solve (parameters of the localisation stage).
        wall_s: wall time, s (compilation included on a first call).
        converged: the solver converged and the cost is consistent with the noise.
        message: what happened, one line.
        crb: Cramer-Rao bounds (one standard deviation): ``magnitude`` (the element
            known), ``added_mass_kg`` or ``stiffness_fraction`` likewise, and
            ``local_parameters``: the bounds of $x$ on the element and its neighbours
            estimated together.
        poorly_determined: the combinations of the local parameters with the smallest
            Fisher eigenvalues: ``eigenvalue``, ``std`` (= eigenvalue^-1/2) and
            ``combination`` (element number -> coefficient).
        localisation: the localisation stage's parameters $x$, shape (B, m).
        candidates: the refined candidates (blade, element, cost, magnitude): the two
            elements the linearised problem at the start explains best one at a time and
            the localisation's largest contribution.
        signals: the fitted channels.
        noise_std: their noise standard deviations.
        window_s: the fitted time span, s.
        pitch_offset_deg: pitch offset: the blade's offset, deg (else None).
        radius_m: point mass: its radius from the rotor apex, m (else None).
        mass_moment_kgm: ice, point mass: the added mass times its radius from the rotor
            apex, kg m (what the rotor speed alone determines).
        wind_speed: with ``fit_wind``: the identified mean wind speed, m/s (else None).
        history: the cost after each accepted step of the final fit.
        localisation_window_s: the time span the blade and element were located on, s
            (``window_s`` is the final refinement's: longer with ``refine_window``).
        inflow: the model's wind (:data:`INFLOWS`): ``"record"``, or ``"estimated"``
            (``noise_std`` is then the scale of the whitened residual's innovations,
            :func:`whitening_filter`).
    """

    fault: str
    blade: int
    element: int | None
    magnitude_name: str
    magnitude: float
    mass_factor: float | None
    added_mass_kg: float | None
    stiffness_fraction: float | None
    cost: float
    expected_cost: float
    iterations: int
    simulations: int
    jacobian_columns: int
    wall_s: float
    converged: bool
    message: str
    crb: dict
    poorly_determined: list
    localisation: np.ndarray
    candidates: list
    signals: tuple
    noise_std: tuple
    window_s: tuple
    pitch_offset_deg: float | None = None
    radius_m: float | None = None
    mass_moment_kgm: float | None = None
    wind_speed: float | None = None
    history: list = dataclasses.field(default_factory=list)
    localisation_window_s: tuple = ()
    inflow: str = "record"

    def to_dict(self) -> dict:
        """The result as JSON-ready values (what ``jaxrotor identify --json`` prints)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["localisation"] = np.asarray(self.localisation).tolist()
        for key in ("signals", "noise_std", "window_s", "localisation_window_s"):
            out[key] = list(getattr(self, key))
        return out


# --- identification -------------------------------------------------------------------------------
def _load(measured):
    import xarray as xr

    from ..system import read_netcdf

    if isinstance(measured, xr.Dataset):
        return measured, "measured"
    if isinstance(measured, (str, os.PathLike)):
        path = Path(measured)
        if not path.is_file():
            raise check.InputError(f"{path}: file not found")
        try:
            return read_netcdf(path), str(path)
        except (OSError, ValueError, TypeError) as err:
            raise check.InputError(f"{path}: not a netCDF file written by jaxrotor simulate ({err})") from None
    raise check.InputError(f"identify.measured: an xarray.Dataset or a netCDF path, got {type(measured).__name__}")


def _element_masses(system: RotorSystem) -> np.ndarray:
    """Each element's mass, kg, shape (B, m)."""
    p = system.structure.elements
    return np.asarray(jnp.mean(p.mass_density, -1)) * np.asarray(p.element_length)[..., None]


def _element_radii(system: RotorSystem) -> np.ndarray:
    r"""Each element's centre of mass from the rotor apex, m, shape (B, m): a density linear
    from $\mu_0$ to $\mu_1$ over the element has its centre at
    $\xi = (\mu_0 + 2\mu_1) / (3(\mu_0 + \mu_1))$ (where ice, which scales the density,
    adds its mass)."""
    p = system.structure.elements
    mu = np.asarray(p.mass_density)
    xi = (mu[..., 0] + 2.0 * mu[..., 1]) / (3.0 * (mu[..., 0] + mu[..., 1]))
    length = np.asarray(p.element_length)[..., None]
    start = np.arange(mu.shape[-2]) * length
    return np.asarray(p.hub_radius)[..., None] + start + xi * length


def _setup(ds, where, kind, settings, turbine, case, start_state):
    """The problem of one fault kind: the intact system, the state at the onset, the samples."""
    from ..turbine import load_openfast, windpact15

    names = signal_names(settings.signals, settings.sources.get("signals", "identify.signals"))
    recorded = {n: ds[n].attrs["noise_std"] for n in names if n in ds and "noise_std" in ds[n].attrs}
    noise = noise_std_of(settings.noise_std, names, settings.sources.get("noise_std", "identify.noise_std"), recorded)
    case = case_from_attrs(dict(ds.attrs), where, case)
    if settings.inflow == "estimated":  # the record's field is replaced: not generated or read
        case = dataclasses.replace(case, turbulence_seed=None, turbulence_intensity=None, bts=None, wind_step=None,
                                   wind_ramp=None, sources={k: v for k, v in case.sources.items()
                                                            if k not in ("turbulence_seed", "turbulence_intensity")})
        case.validate()
    if case.structural_model == "fem":
        raise check.InputError(f"{case.source('structural_model')}: identify runs the modal models ('reduced', "
                               "'elastodyn'), got 'fem' (stiff: too slow to differentiate many times)")
    onset = settings.onset
    onset_source = settings.sources.get("onset", "identify.onset")
    if onset is None:
        onset, onset_source = float(ds.attrs.get("fault_onset", 0.0)), f"{where}: attribute fault_onset"
    t = time_base(ds, where)
    if not t[0] - 1e-9 <= onset < t[-1]:
        raise check.InputError(f"{onset_source}: the fault onset {onset:g} s must lie in the record's Time "
                               f"{t[0]:g}-{t[-1]:g} s")
    if settings.refine_window is not None and onset + settings.refine_window > t[-1] + 1e-9:
        raise check.InputError(f"{settings.sources.get('refine_window', 'identify.refine_window')}: the refinement's "
                               f"window {settings.refine_window:g} s from the onset {onset:g} s ends after the "
                               f"record's Time {t[0]:g}-{t[-1]:g} s")
    t_end = min(onset + settings.window, float(t[-1]))
    ts, values = measured_signals(ds, names, onset, t_end, settings.sample_rate, where)
    # the record is checked before anything is built or compiled
    if turbine is None:
        turbine = load_openfast(case.fst, polar_smoothing=case.polars) if case.fst else windpact15(case.polars)
    system, y0, _ = system_from_case(case, turbine)
    if settings.inflow == "estimated":
        system = _with_estimated_inflow(system, ds, where)
    if start_state is not None:
        y_onset = start_state
    elif onset > 0:
        y_onset = simulate(system, onset, y0, dt_save=onset, rtol=case.rtol, atol=case.atol).y_end
    else:
        y_onset = y0
    problem = IdentificationProblem(system=system, y0=y_onset, t0=jnp.asarray(onset, float), t1=jnp.asarray(ts[-1], float),
                       ts=jnp.asarray(ts), measured=jnp.asarray(values), noise=jnp.asarray(noise),
                       model=IceModel(n_blades=system.n_blades, n_elements=case.n_elements),
                       signals=names, n_flap=case.n_flap, n_edge=case.n_edge, n_elements=case.n_elements,
                       rtol=case.rtol, atol=case.atol,
                       max_steps=int(min(case.max_steps, MAX_STEPS_PER_SECOND * (ts[-1] - onset) + 1000)),
                       fit_wind=bool(settings.fit_wind),
                       wind_speed=float(case.wind_speed))
    if settings.inflow == "estimated":
        problem = _with_residual_whitening(problem)
    return _with_kind(problem, kind)


def _with_estimated_inflow(system: RotorSystem, ds, where: str) -> RotorSystem:
    """The system with the record's rotor-effective wind (:func:`rotor_effective_wind`)
    in place of its hub-height wind, under the case's shear."""
    t = time_base(ds, where)
    pitch_names = [f"BldPitch{b + 1}" for b in range(system.n_blades)]
    for name in ("RotSpeed", "GenTq", *pitch_names):
        if name not in ds:
            raise check.InputError(f"{where}: the estimated inflow needs the channel {name}, which the record lacks")
    pitch = np.deg2rad(np.mean([np.asarray(ds[n].values, float) for n in pitch_names], axis=0))
    wind = rotor_effective_wind(system, t, np.asarray(ds["RotSpeed"].values, float) / RPM_PER_RAD_S,
                                np.asarray(ds["GenTq"].values, float) * 1e3, pitch, where=where)
    if isinstance(system.wind, PowerLawShear):
        return eqx.tree_at(lambda s: s.wind.base, system, wind)
    return eqx.tree_at(lambda s: s.wind, system, wind)


#: the intact model's signals, compiled once per problem layout (the residual's scale of an
#: estimated inflow)
_signals_jit = eqx.filter_jit(lambda problem, x: model_signals(problem, x))


def _intact_residual(problem: IdentificationProblem) -> np.ndarray:
    """The intact model's signals minus the record, shape (n, k), in the signals' units."""
    return np.asarray(_signals_jit(problem, jnp.zeros(problem.n_parameters))) - np.asarray(problem.measured)


def _with_residual_whitening(problem: IdentificationProblem, x=None, intact=None) -> IdentificationProblem:
    r"""An estimated inflow leaves a residual the sensor noise does not explain (what the
    disc-averaged wind cannot say about each blade's inflow), coloured in time. Each signal
    gets an autoregressive model of the model's residual at the parameters ``x`` (flat,
    shape (P,); default: the intact model, before anything is fitted;
    :func:`whitening_filter`), and the fit runs on the whitened residual with the
    innovations' scale as the noise: its cost is a likelihood of the coloured residual,
    $\tfrac12 N$ where the model explains the record, and the Cramer-Rao bounds hold for it.
    ``intact_cost`` is the intact model's cost under the same filter. The intact residual
    holds the fault's own signature, a line at 1P that its filter notches out (and with it
    most of what the fit would see), so the final fits re-estimate the filter on their own
    residual (:func:`_fit_with_noise_model`). ``intact``: the intact residual
    (:func:`_intact_residual`) where the caller has it. One or two solves."""
    if intact is None:
        intact = _intact_residual(problem)
    e = intact if x is None else np.asarray(_signals_jit(problem, jnp.asarray(x, float))) - np.asarray(
        problem.measured)
    if not (np.all(np.isfinite(intact)) and np.all(np.isfinite(e))):
        raise SimulationError("identify: the model with the estimated inflow did not run over the window")
    coefficients, s = whitening_filter(e)
    s = np.maximum(s, 1e-12)
    intact_cost = 0.5 * float(jnp.sum(whiten(jnp.asarray(intact / s), jnp.asarray(coefficients)) ** 2))
    return dataclasses.replace(problem, noise=jnp.asarray(s), whitening=jnp.asarray(coefficients),
                               intact_cost=jnp.asarray(intact_cost))


#: with an estimated inflow, the most times a final fit re-estimates the residual's
#: whitening filter on its own residual and fits again (iterated generalised least squares)
WHITENING_PASSES = 3

#: ... until the fitted parameters change by less than this, relative (or absolute below 1)
WHITENING_TOLERANCE = 1e-2


def _fit_with_noise_model(problem: IdentificationProblem, masks, theta, free, settings, columns=None):
    r"""Levenberg-Marquardt from ``theta`` over ``free`` (``masks``: ``(mask_sq, mask_lin,
    sqrt_lam)``, :func:`_residuals`). With an estimated inflow the noise model is estimated
    with the parameters: the whitening filter on the residual at ``theta``, a fit, the filter
    on the fit's residual, ... (at most :data:`WHITENING_PASSES` fits, until the parameters
    change by less than :data:`WHITENING_TOLERANCE`): the iterated prediction-error method
    (Ljung 1999, ch. 10.1; the iterated feasible GLS of econometrics). A filter of the intact
    model's residual would take the fault's 1P signature for noise: on a 600 s ice record
    in an unknown field it left the added mass 20-40 % low.

    Returns:
        ``(fit, problem, iterations, evaluations)``: the last fit, the problem whose
        whitening it used, and the iterations and simulations of every pass.
    """
    mask_sq, mask_lin, _ = masks
    to_x = lambda th: np.asarray(mask_sq) * th**2 + np.asarray(mask_lin) * th  # noqa: E731
    passes = WHITENING_PASSES if problem.whitening is not None else 1
    iterations = evaluations = 0
    intact = None if problem.whitening is None else _intact_residual(problem)  # one solve for every pass
    evaluations += intact is not None
    for _ in range(passes):
        start = to_x(theta)
        if problem.whitening is not None:
            problem = _with_residual_whitening(problem, start, intact)
            evaluations += 1
        fit = levenberg_marquardt((problem, *masks), theta, np.asarray(free, int), settings.max_iterations,
                                   columns=columns)
        iterations, evaluations, theta = iterations + fit.iterations, evaluations + fit.evaluations, fit.theta
        if np.all(np.abs(to_x(theta)[free] - start[free]) <= WHITENING_TOLERANCE * np.maximum(np.abs(start[free]), 1.0)):
            break
    return fit, problem, iterations, evaluations


def _refinement_problem(ds, where: str, problem: IdentificationProblem, settings: IdentifySettings) -> IdentificationProblem | None:
    """The same problem on the ``refine_window`` from the onset, with sparse tangents (None
    without a refinement window longer than the window)."""
    if settings.refine_window is None or settings.refine_window <= settings.window:
        return None
    onset = float(problem.t0)
    ts, values = measured_signals(ds, problem.signals, onset, onset + settings.refine_window, settings.sample_rate,
                                  where)
    steps = int(MAX_STEPS_PER_SECOND * (ts[-1] - onset) + 1000)
    long = dataclasses.replace(problem, t1=jnp.asarray(ts[-1], float), ts=jnp.asarray(ts),
                               measured=jnp.asarray(values), max_steps=max(problem.max_steps, steps),
                               sparse_tangents=True)
    return long if problem.whitening is None else _with_residual_whitening(long)


def _with_kind(problem: IdentificationProblem, kind: str) -> IdentificationProblem:
    """The same record and case with the :class:`FaultModel` of another fault kind."""
    nb, m = problem.model.n_blades, problem.model.n_elements
    rotor = problem.system.turbine.rotor
    extra = dict(hub_radius=float(rotor.hub_radius), tip_radius=float(rotor.tip_radius)) if kind == "point-mass" \
        else {}
    return eqx.tree_at(lambda p: p.model, problem, FAULT_MODELS[kind](n_blades=nb, n_elements=m, **extra))


def _expected_cost(problem: IdentificationProblem) -> float:
    r"""The cost the noise alone gives: $\tfrac12 N$ for $N$ samples of white noise of the
    stated $\sigma_k$ (with an estimated inflow: of the whitened residual's innovations)."""
    return 0.5 * int(problem.measured.size)


def _noise_bound(problem: IdentificationProblem) -> float:
    """The largest cost the noise explains: 4 x its expectation, plus 5 sigma."""
    expected = _expected_cost(problem)
    return 4.0 * expected + 5.0 * np.sqrt(expected)


#: with an estimated inflow a fault is detected where it lowers the intact model's cost by
#: at least this much: a likelihood ratio of a 5-sigma change of one parameter
DETECTION_COST_DROP = 12.5


def _verdict(fit: Fit, problem: IdentificationProblem, kind: str, where: str, max_iterations: int) -> tuple[bool, str]:
    """``(converged, message)`` of a final fit: converged and consistent with the noise
    (with an estimated inflow: converged, consistent with the measured residual and
    lowering the intact model's cost by :data:`DETECTION_COST_DROP`)."""
    consistent = fit.cost <= _noise_bound(problem)
    expected = _expected_cost(problem)
    if not fit.converged:
        return False, f"the refinement did not converge in {max_iterations} iterations (cost {fit.cost:.4g})"
    if not consistent:
        return False, (f"the best {kind} fault leaves a cost of {fit.cost:.4g}, more than the noise explains "
                       f"(~{expected:.4g}): another fault kind, a wrong case or a noise level set too low")
    if problem.intact_cost is None:
        return True, f"{kind} on {where}: cost {fit.cost:.4g} (noise ~{expected:.4g})"
    intact = float(problem.intact_cost)
    note = (f"inflow estimated from the record: the residual whitened by an autoregressive model of the intact "
            f"model's, whose cost is {intact:.4g}")
    if intact - fit.cost < DETECTION_COST_DROP:
        return False, (f"the best {kind} fault ({where}) lowers the cost only from {intact:.4g} to {fit.cost:.4g}, "
                       f"less than {DETECTION_COST_DROP:g}: no fault the signals can tell from the unmodelled "
                       "inflow")
    return True, f"{kind} on {where}: cost {fit.cost:.4g} (noise and unmodelled inflow ~{expected:.4g}; {note})"


def _fisher(problem: IdentificationProblem, x, index) -> tuple[np.ndarray, np.ndarray]:
    """The Fisher information $J^\top J$ of the noise-normalised signals in the linear
    parameters ``x`` (flat) over the flat ``index``, and the residuals: one solve."""
    ones, zeros = np.ones(problem.n_parameters), np.zeros(problem.n_parameters)
    r, jac = value_and_jacobian(x, (problem, zeros, ones, 0.0), columns=index)
    jd = jac[: int(problem.measured.size)][:, index]
    return jd.T @ jd, r


def _covariance(fisher: np.ndarray) -> np.ndarray:
    """$F^{-1}$, or the pseudo-inverse where $F$ is singular to round-off."""
    try:
        return np.linalg.inv(fisher)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(fisher, rcond=1e-12)


def _weak_combinations(fisher: np.ndarray, labels) -> list:
    """The least determined combinations (eigenvectors of the smallest eigenvalues)."""
    w, v = np.linalg.eigh(fisher)
    return [{"eigenvalue": float(w[k]), "std": float(1 / np.sqrt(w[k])) if w[k] > 0 else float("inf"),
             "combination": {lab: round(float(v[n, k]), 4) for n, lab in enumerate(labels)}}
            for k in range(len(w)) if w[k] < 1e-2 * w[-1] or k == 0]


def _wind(problem: IdentificationProblem, theta) -> float | None:
    return problem.wind_speed + float(wind_shift(theta[problem.n_fault])) if problem.fit_wind else None


def _wind_slope(problem: IdentificationProblem, theta) -> float:
    """d(shift)/du at the result: the wind's bound in m/s from its parameter's."""
    return float(1.0 - np.tanh(theta[problem.n_fault] / MAX_WIND_SHIFT) ** 2) if problem.fit_wind else 1.0


#: candidate elements from the linearised screening, besides the localisation's
N_SCREENED = 2


def _identify_elementwise(problem: IdentificationProblem, settings: IdentifySettings, t_start: float,
                          long: IdentificationProblem | None = None) -> Identification:
    """Ice or stiffness loss: localisation over every element, refinement of one (module
    docstring); with a ``long`` problem (``refine_window``) the located element's magnitude
    and the wind are refined once more on it, and the bounds are its."""
    model = problem.model
    short = problem
    nb, m = model.n_blades, model.n_elements
    nf, wind = problem.n_fault, problem.wind_index
    n_data = int(problem.measured.size)
    mask_sq = np.r_[np.ones(nf), np.zeros(len(wind))]
    mask_lin = 1.0 - mask_sq
    # 1. localisation: every blade and element, the L1 penalty lam * sum(x) = lam * sum(theta^2)
    sqrt_lam = jnp.sqrt(settings.sparsity * 2.0 * _expected_cost(problem))
    theta0 = np.r_[np.full(nf, np.sqrt(0.02)), np.zeros(len(wind))]
    fit = levenberg_marquardt((problem, mask_sq, mask_lin, sqrt_lam), theta0, np.arange(problem.n_parameters),
                               settings.max_iterations)
    iterations, evaluations = fit.iterations, fit.evaluations
    x_loc = (fit.theta[:nf] ** 2).reshape(nb, m)
    contrib = (np.linalg.norm(fit.jac[:n_data, :nf], axis=0) * np.abs(fit.theta[:nf]) / 2.0).reshape(nb, m)
    # the elements the linearised problem at the start explains best one at a time (the
    # first step of matching pursuit: J_x = J_theta / (2 theta_0), x_i >= 0)
    j0 = fit.jac0[:n_data, :nf] / (2.0 * theta0[:nf])
    r0 = fit.r0[:n_data]
    norm2 = np.maximum(np.sum(j0**2, axis=0), 1e-300)
    x_lin = -(j0.T @ r0) / norm2
    gain = np.where(x_lin > 0, (j0.T @ r0) ** 2 / norm2, 0.0)
    picks = [int(i) for i in np.argsort(gain)[::-1][:N_SCREENED]]
    b_loc = int(np.argmax(contrib.sum(axis=1)))
    picks.append(b_loc * m + int(np.argmax(contrib[b_loc])))
    # 2. refinement of the magnitude alone on each candidate element, without penalty
    candidates, tried = [], set()

    def refine(i):
        nonlocal iterations, evaluations
        tried.add(i)
        b, e = divmod(i, m)
        sq = np.zeros(problem.n_parameters)
        sq[i] = 1.0
        # the misfit is not convex in a large magnitude (a shifted blade frequency moves the
        # phase of the response): start from the screening's or the localisation's estimate,
        # at most 3, and once more from 0.3 when that leaves more than the noise explains
        best_f = None
        for x0 in (float(np.clip(max(x_lin[i], x_loc[b, max(e - 1, 0):e + 2].sum()), 1e-3, 3.0)), 0.3):
            th = np.zeros(problem.n_parameters)
            th[i] = np.sqrt(x0)
            th[wind] = fit.theta[wind]
            f = levenberg_marquardt((problem, sq, mask_lin, 0.0), th, np.array([i, *wind]),
                                     settings.max_iterations)
            iterations, evaluations = iterations + f.iterations, evaluations + f.evaluations
            if best_f is None or f.cost < best_f.cost:
                best_f = f
            if best_f.cost <= _noise_bound(problem):
                break
        candidates.append(((b, e), best_f))

    for i in dict.fromkeys(picks):
        refine(i)
    for _ in range(m):  # then the neighbours of the best, until it is better than both
        (b, e), _f = min(candidates, key=lambda c: c[1].cost)
        todo = [b * m + n for n in (e - 1, e + 1) if 0 <= n < m and b * m + n not in tried]
        if not todo:
            break
        for i in todo:
            refine(i)
    (blade, e_best), best = min(candidates, key=lambda c: c[1].cost)
    i_best = blade * m + e_best

    def neighbourhood(i):
        b, e = divmod(i, m)
        return [b * m + n for n in range(max(e - 1, 0), min(e + 2, m))]

    def finish(problem, best, iterations, evaluations, i_best=i_best) -> Identification:
        """Bounds, verdict and result at the fit ``best`` on ``problem``, the fault at the
        flat location ``i_best``."""
        blade, e_best = divmod(i_best, m)
        local = neighbourhood(i_best)
        # other locations the noise cannot rule out (e.g. a heavier root element for a mass
        # further out: rotor speed sees the first moment), on the localisation's window
        # (none for a location the long window's rescreening found: not refined on the short one)
        short_cost = min((f.cost for (b, e), f in candidates if b * m + e == i_best), default=-np.inf)
        rivals = [(b, e, f.cost) for (b, e), f in candidates
                  if (b != blade or abs(e - e_best) > 1) and f.cost <= short_cost + 4.0 * np.sqrt(_expected_cost(short))]
        x_best = float(best.theta[i_best] ** 2)
        # Fisher information in x at the result (linear parametrisation: J = dr/dx), over
        # the element and its neighbours, and the wind
        x_full = np.zeros(problem.n_parameters)
        x_full[i_best] = x_best
        x_full[wind] = best.theta[wind]
        fisher, _ = _fisher(problem, x_full, local + wind)
        evaluations += 1
        k_self = local.index(i_best)
        known = [k_self, *range(len(local), len(local) + len(wind))]  # the element known, the wind not
        cov_known = _covariance(fisher[np.ix_(known, known)])
        crb_x = float(np.sqrt(max(cov_known[0, 0], 0.0)))
        cov = _covariance(fisher)
        crb_local = np.sqrt(np.maximum(np.diag(cov), 0.0))
        labels = [int(i % m) + 1 for i in local] + ["wind"] * len(wind)
        weak = _weak_combinations(fisher, labels)
        mag = float(model.magnitudes(np.array(x_best)))
        converged, message = _verdict(best, problem, model.kind, f"blade {blade + 1}, element {e_best + 1}",
                                      settings.max_iterations)
        if converged and rivals:
            message += ("; also consistent with the noise" + (" of the localisation's window" if long else "") + ": "
                        + ", ".join(f"blade {b + 1}, element {e + 1} (cost {c:.4g})" for b, e, c in rivals))
        ice = model.kind == "ice"
        crb = {"magnitude": float(crb_x * (np.exp(-x_best) if model.kind == "stiffness" else 1.0)),
               "local_parameters": {int(i % m) + 1: float(c) for i, c in zip(local, crb_local)}}
        if wind:
            crb["wind_speed"] = float(np.sqrt(max(cov_known[-1, -1], 0.0))) * _wind_slope(problem, best.theta)
        extra = {}
        if ice:
            masses, radii = _element_masses(problem.system), _element_radii(problem.system)
            crb["added_mass_kg"] = float(crb_x * masses[blade, e_best])
            # the first moment: its bound with the mass free over the three elements
            c = np.r_[[masses[blade, i % m] * radii[blade, i % m] for i in local], np.zeros(len(wind))]
            crb["mass_moment_kgm"] = float(np.sqrt(max(c @ cov @ c, 0.0)))
            extra = dict(added_mass_kg=float(x_best * masses[blade, e_best]),
                         mass_moment_kgm=float(x_best * masses[blade, e_best] * radii[blade, e_best]))
        else:
            crb["stiffness_fraction"] = crb["magnitude"]
        return Identification(
            fault=model.kind, blade=blade + 1, element=e_best + 1, magnitude_name=model.magnitude_name, magnitude=mag,
            mass_factor=mag if ice else None, added_mass_kg=extra.get("added_mass_kg"),
            stiffness_fraction=None if ice else mag, cost=float(best.cost), expected_cost=_expected_cost(problem),
            iterations=iterations, simulations=evaluations, jacobian_columns=problem.n_parameters,
            wall_s=time.perf_counter() - t_start, converged=converged, message=message, crb=crb,
            poorly_determined=weak, localisation=x_loc,
            candidates=[(b + 1, e + 1, float(f.cost), float(model.magnitudes(np.array(f.theta[b * m + e] ** 2))))
                        for (b, e), f in candidates],
            signals=problem.signals, noise_std=tuple(float(v) for v in np.asarray(problem.noise)),
            window_s=(float(problem.t0), float(problem.t1)), mass_moment_kgm=extra.get("mass_moment_kgm"),
            wind_speed=_wind(problem, best.theta), history=best.history,
            localisation_window_s=(float(short.t0), float(short.t1)))

    # 3. with a long window, the magnitude (and the wind) once more on it; there the blade's
    # other elements are screened again at that fit (a short window in an unknown field
    # can take a mid-span mass for a lighter one near the tip)
    located = finish(short, best, iterations, evaluations)

    def masks_at(i):
        sq = np.zeros(problem.n_parameters)
        sq[i] = 1.0
        return sq, mask_lin, 0.0

    if long is None:
        return _refined_on(None, finish, located, masks_at(i_best), best.theta, [i_best, *wind], settings,
                           columns=neighbourhood(i_best) + wind, short=short)
    fit, long, its, evs = _fit_with_noise_model(long, masks_at(i_best), best.theta, [i_best, *wind], settings,
                                                columns=neighbourhood(i_best) + wind)
    iterations, evaluations = iterations + its, evaluations + evs
    walked, fit, long, i_walk, its, evs = _walked_to_neighbour(long, fit, i_best, m, wind, settings, masks_at,
                                                               model.kind == "ice")
    iterations, evaluations = iterations + its, evaluations + evs
    moved, fit, long, i_final, its, evs = _rescreened(long, fit, i_walk, blade, m, wind, settings, masks_at)
    iterations, evaluations = iterations + its, evaluations + evs
    result = finish(long, fit, iterations, evaluations, i_final)
    if walked is None and moved is None:
        return _with_localisation_bounds(result, located)
    (a, b), (la, lb) = result.window_s, located.window_s  # (the short window's bounds are another element's)
    return dataclasses.replace(result, message=result.message + f" (located on {la:g}-{lb:g} s, refined on "
                                                                f"{a:g}-{b:g} s){walked or ''}{moved or ''}")


def _walked_to_neighbour(long: IdentificationProblem, fit, i_best: int, m: int, wind, settings, masks_at, ice: bool):
    r"""The long window's fit at ``i_best`` against its neighbours on the blade: each
    neighbour's magnitude is fitted on the long window (for ice from the same added first
    moment, $x_n = x_i\, m_i r_i / (m_n r_n)$, what the localisation's window determined
    best), under the incumbent's noise model, and the fault walks to the lower cost until
    it beats both neighbours: the localisation's own refinement, on the long window (a few
    seconds can leave a mass on the element beside its own with the moment right and the
    factor off: 20 steady 12 m/s faults located on 5 s and refined on 60 s with the
    deflections, 5 on a neighbour, their factors -5 to +21 % off, all 20 on their element
    after the walk). No margin: the lowest cost is the maximum-likelihood element, and
    with :data:`RESCREEN_COST_DROP` (4.5) three of those five stayed put. Where the record
    cannot tell the neighbours apart (the rotor speed alone sees the first moment) the walk
    goes along the blade on noise, keeping the moment, at 1.2-1.8 x the wall time (4 trials
    of 600 s). The winner is then fitted under its own noise model
    (:func:`_fit_with_noise_model`).

    Returns:
        ``(note, fit, problem, i, iterations, evaluations)``: ``note`` the message's
        addition where the fault moved (else None).
    """
    b, e0 = divmod(i_best, m)
    weight = _element_masses(long.system)[b] * _element_radii(long.system)[b] if ice else np.ones(m)
    tried = {e0}
    e, best = e0, fit
    iterations = evaluations = 0
    for _ in range(m):
        todo = [n for n in (e - 1, e + 1) if 0 <= n < m and n not in tried]
        better = None
        for n in todo:
            tried.add(n)
            theta = np.zeros(long.n_parameters)
            x0 = float(best.theta[b * m + e] ** 2) * weight[e] / weight[n]
            theta[b * m + n] = np.sqrt(float(np.clip(x0, 1e-3, 3.0)))
            theta[wind] = best.theta[wind]
            f = levenberg_marquardt((long, *masks_at(b * m + n)), theta, np.array([b * m + n, *wind]),
                                    settings.max_iterations)
            iterations, evaluations = iterations + f.iterations, evaluations + f.evaluations + 1
            if f.cost < best.cost and (better is None or f.cost < better[1].cost):
                better = (n, f)
        if better is None:
            break
        e, best = better
    if e == e0:
        return None, fit, long, i_best, iterations, evaluations
    note = (f"; moved from element {e0 + 1} to its neighbour {e + 1} on the refinement window (cost "
            f"{fit.cost:.6g} there against {best.cost:.6g})")
    return _moved(note, long, best, b * m + e, wind, settings, masks_at, iterations, evaluations)


def _moved(note: str, long: IdentificationProblem, fit, i: int, wind, settings, masks_at, iterations: int,
           evaluations: int):
    """The long window's fault moved to the flat location ``i`` (``fit`` there, under the
    incumbent's noise model): with an estimated inflow, fitted once more under its own
    (:func:`_fit_with_noise_model`). Returns ``(note, fit, problem, i, iterations,
    evaluations)``, as :func:`_walked_to_neighbour` and :func:`_rescreened`."""
    if long.whitening is None:
        return note, fit, long, i, iterations, evaluations
    final, problem, its, evs = _fit_with_noise_model(long, masks_at(i), fit.theta, np.array([i, *wind]), settings)
    return note, final, problem, i, iterations + its, evaluations + evs


#: the long window's rescreening moves the fault to another element of its blade where that
#: lowers the long window's cost by at least this much (a 3-sigma change of one parameter)
RESCREEN_COST_DROP = 4.5


def _rescreened(long: IdentificationProblem, fit, i_best: int, blade: int, m: int, wind, settings, masks_at):
    r"""The long window's fit ``fit`` at the flat location ``i_best``, screened against the
    blade's other elements (not its neighbours): at the fit, with $J$ the linear
    parameters' Jacobian (one solve with the blade's tangents) and $r$ the residual, the
    mass moved from $i$ to $j$ changes the residual by about $J_j x_j - J_i x_i$; the $j$
    whose least-squares $x_j \ge 0$ lowers the linearised cost most is refined from that
    $x_j$, and replaces $i$ where its cost is lower by :data:`RESCREEN_COST_DROP`. Both
    costs under one noise model, the incumbent's (with an estimated inflow each fit's own
    whitening would make every cost about $\tfrac12 N$); the winner is then fitted under its
    own (:func:`_fit_with_noise_model`).

    Returns:
        ``(note, fit, problem, i, iterations, evaluations)``: ``note`` the message's
        addition where the fault moved (else None), ``problem`` the one whose whitening the
        fit used.
    """
    x = np.zeros(long.n_parameters)
    x[i_best] = fit.theta[i_best] ** 2
    x[wind] = fit.theta[wind]
    columns = [blade * m + e for e in range(m)]
    ones, zeros = np.ones(long.n_parameters), np.zeros(long.n_parameters)
    r, jac = value_and_jacobian(x, (long, zeros, ones, 0.0), columns=columns + list(wind))
    n = int(long.measured.size)
    r, jac = r[:n], jac[:n]
    base = r - jac[:, i_best] * x[i_best]  # the residual without the fault's linear part
    e_best = i_best - blade * m
    cost, base_cost = 0.5 * float(r @ r), 0.5 * float(base @ base)
    best_j, best_drop, best_x = None, 0.0, 0.0
    for e in range(m):
        if abs(e - e_best) <= 1:
            continue
        j = blade * m + e
        norm2 = float(jac[:, j] @ jac[:, j])
        if norm2 <= 0.0:
            continue
        xj = -float(jac[:, j] @ base) / norm2
        if xj <= 0.0:
            continue
        drop = cost - (base_cost - 0.5 * xj * xj * norm2)
        if drop > best_drop:
            best_j, best_drop, best_x = j, drop, xj
    if best_j is None:
        return None, fit, long, i_best, 0, 1
    theta = np.zeros(long.n_parameters)
    theta[best_j] = np.sqrt(float(np.clip(best_x, 1e-3, 3.0)))
    theta[wind] = fit.theta[wind]
    free = np.array([best_j, *wind])
    other = levenberg_marquardt((long, *masks_at(best_j)), theta, free, settings.max_iterations)
    its, evs = other.iterations, other.evaluations + 1
    if not other.cost < fit.cost - RESCREEN_COST_DROP:
        return None, fit, long, i_best, its, evs
    note = (f"; moved from element {e_best + 1} to {best_j - blade * m + 1} on the refinement window (cost "
            f"{fit.cost:.6g} there against {other.cost:.6g}, under the first one's noise model)")
    return _moved(note, long, other, best_j, wind, settings, masks_at, its, evs)


#: with an estimated inflow, a pitch offset is fitted as every blade's and reported relative
#: to the other blades' mean: the disc-uniform estimated wind leaves a mismatch common to the
#: three blades (the turbulent field's own effect on the mean loads), which a one-blade fit
#: took partly into the blade's offset. Measured on a noise-free 600 s record in an unknown
#: field (blade 1 at -2.16 deg): the one-blade Gauss-Newton step from the truth +0.021 deg
#: (bound 0.021), every blade's +0.059, +0.051, +0.059 (their mean the collective part), the
#: relative offset +0.005 (bound 0.026); over 20 noisy trials the one-blade fit was biased
#: by +0.033 deg (1.7 bounds) whatever the offset's sign.
RELATIVE_OFFSET_INFLOWS = ("estimated",)


def _identify_pitch_offset(problem: IdentificationProblem, settings: IdentifySettings, t_start: float,
                           long: IdentificationProblem | None = None) -> Identification:
    r"""A pitch misalignment: (1) every blade's offset (and the wind) fitted together from
    zero; the blade is the one of the largest $|\Delta\beta|$; (2) its offset alone refined
    (the other blades at the collective pitch). The bound is that of the offset with the
    blade known; the weak combinations are over every blade's offset (with the rotor speed
    alone only their sum is seen). With a ``long`` problem (``refine_window``) the blade's
    offset and the wind are refined once more on it, and the bounds are its. With an
    estimated inflow (:data:`RELATIVE_OFFSET_INFLOWS`) the final fit frees every blade's
    offset and the result is the blade's offset relative to the others' mean,
    $\Delta\beta_b - \tfrac12(\Delta\beta_{o_1} + \Delta\beta_{o_2})$, its bound from the
    full covariance; the others' mean is reported as the collective part
    (``crb["collective_offset_deg"]``, what the inflow model's error takes)."""
    model = problem.model
    short = problem
    nb, wind = model.n_blades, problem.wind_index
    ones, zeros = np.ones(problem.n_parameters), np.zeros(problem.n_parameters)
    every = levenberg_marquardt((problem, zeros, ones, 0.0), zeros, np.arange(problem.n_parameters),
                                 settings.max_iterations)
    blade = int(np.argmax(np.abs(every.theta[:nb])))
    others = [b for b in range(nb) if b != blade]
    th = np.zeros(problem.n_parameters)
    th[blade] = every.theta[blade]
    th[wind] = every.theta[wind]
    best = levenberg_marquardt((problem, zeros, ones, 0.0), th, np.array([blade, *wind]), settings.max_iterations)
    relative = settings.inflow in RELATIVE_OFFSET_INFLOWS

    def finish(problem, best, iterations, evaluations, every_blade=False) -> Identification:
        """Bounds, verdict and result at the fit ``best`` on ``problem`` (``every_blade``:
        a fit of every blade's offset, reported relative to the others)."""
        fisher, _ = _fisher(problem, best.theta, list(range(problem.n_parameters)))
        cov = _covariance(fisher)
        known = [blade, *wind]
        cov_known = _covariance(fisher[np.ix_(known, known)])
        offset = float(best.theta[blade])
        crb = {"magnitude": float(np.sqrt(max(cov_known[0, 0], 0.0))),
               "local_parameters": {f"blade {b + 1}": float(v) for b, v in
                                    enumerate(np.sqrt(np.maximum(np.diag(cov)[:nb], 0.0)))}}
        note = ""
        if every_blade:  # the offset relative to the others
            g = np.zeros(problem.n_parameters)
            g[blade], g[others] = 1.0, -1.0 / len(others)
            common = float(np.mean(best.theta[others]))
            offset -= common
            crb["magnitude"] = float(np.sqrt(max(g @ cov @ g, 0.0)))
            h = np.zeros(problem.n_parameters)
            h[others] = 1.0 / len(others)
            crb["collective_offset_deg"] = common
            crb["collective_offset_bound_deg"] = float(np.sqrt(max(h @ cov @ h, 0.0)))
            note = (f"; relative to the other blades' mean offset {common:+.3g} deg (+/- "
                    f"{crb['collective_offset_bound_deg']:.2g}), the common part the estimated inflow's model error "
                    f"takes")
        crb["pitch_offset_deg"] = crb["magnitude"]
        if wind:
            crb["wind_speed"] = float(np.sqrt(max(cov_known[-1, -1], 0.0))) * _wind_slope(problem, best.theta)
        converged, message = _verdict(best, problem, model.kind, f"blade {blade + 1}", settings.max_iterations)
        message += note
        # another blade misaligned: its offset in the fit of every blade (with every blade free in
        # the final fit, that fit's, about the others' common part)
        seen, common_part = (best.theta, float(np.mean(best.theta[others]))) if every_blade else (every.theta, 0.0)
        also = [b for b in others if abs(seen[b] - common_part) > 3.0 * crb["local_parameters"][f"blade {b + 1}"]]
        if converged and also:
            message += ("; every blade fitted together also gives " + ", ".join(
                f"blade {b + 1} {seen[b] - common_part:+.3g} deg" for b in also) + (
                " about their common part" if every_blade else "") + " (more than one blade misaligned?)")
        return Identification(
            fault=model.kind, blade=blade + 1, element=None, magnitude_name=model.magnitude_name, magnitude=offset,
            mass_factor=None, added_mass_kg=None, stiffness_fraction=None, cost=float(best.cost),
            expected_cost=_expected_cost(problem), iterations=iterations, simulations=evaluations + 1,
            jacobian_columns=problem.n_parameters, wall_s=time.perf_counter() - t_start, converged=converged,
            message=message, crb=crb,
            poorly_determined=_weak_combinations(fisher, [f"blade {b + 1}" for b in range(nb)] + ["wind"] * len(wind)),
            localisation=every.theta[:nb].reshape(nb, 1),
            candidates=[(b + 1, None, float(every.cost), float(every.theta[b])) for b in range(nb)],
            signals=problem.signals, noise_std=tuple(float(v) for v in np.asarray(problem.noise)),
            window_s=(float(problem.t0), float(problem.t1)), pitch_offset_deg=offset,
            wind_speed=_wind(problem, best.theta), history=best.history,
            localisation_window_s=(float(short.t0), float(short.t1)))

    result = finish(short, best, every.iterations + best.iterations, every.evaluations + best.evaluations)
    free = list(range(nb)) + wind if relative else [blade, *wind]
    return _refined_on(long, functools.partial(finish, every_blade=relative), result, (zeros, ones, 0.0), best.theta,
                       free, settings,
                       columns=np.arange(problem.n_parameters), short=short)


def _refined_on(long, finish, located: Identification, masks, theta, free, settings, columns=None,
                short: IdentificationProblem | None = None) -> Identification:
    """``located`` (the short window's result) without a ``long`` problem; else its fit
    ``theta`` refined on ``long`` over ``free`` (``masks``: ``(mask_sq, mask_lin,
    sqrt_lam)``; ``columns``: the tangents, default ``free``), its result by ``finish``
    with the short window's bounds beside. With an estimated inflow and no ``long`` problem
    the fit is refined on ``short`` under its own residual's whitening
    (:func:`_fit_with_noise_model`)."""
    target = long if long is not None else short
    if target is None or (long is None and target.whitening is None):
        return located
    fit, target, iterations, evaluations = _fit_with_noise_model(target, masks, theta, free, settings,
                                                                 columns=columns)
    result = finish(target, fit, located.iterations + iterations, located.simulations + evaluations)
    return result if long is None else _with_localisation_bounds(result, located)


def _with_localisation_bounds(result: Identification, located: Identification) -> Identification:
    """The long window's ``result`` with the bounds of the localisation's window (``located``)
    beside its own, in ``crb["localisation_window"]``, and its message saying so."""
    short = {k: v for k, v in located.crb.items() if k != "local_parameters"}
    (a, b), (la, lb) = result.window_s, located.window_s
    gain = located.crb["magnitude"] / result.crb["magnitude"] if result.crb["magnitude"] > 0 else float("inf")
    return dataclasses.replace(result, crb={**result.crb, "localisation_window": short},
                               message=result.message + f" (located on {la:g}-{lb:g} s, refined on {a:g}-{b:g} s: "
                                                        f"the magnitude's bound {gain:.3g} x smaller)")


def _identify_point_mass(problem: IdentificationProblem, settings: IdentifySettings, t_start: float,
                         long: IdentificationProblem | None = None) -> Identification:
    r"""A point mass: (1) the ice identification (mass spread over elements) finds the
    blade, the element and the added mass; (2) the mass $m$ and its radius $r$ are refined
    from there. The Fisher information is reported in $(m, r)$ and the weak combination in
    their relative changes $(\delta m / m, \delta r / r)$: with the rotor speed alone it is
    close to $(1, -1)/\sqrt 2$, the first moment $m r$ held. With a ``long`` problem
    (``refine_window``) the mass, the radius and the wind are refined once more on it, and
    the bounds are its."""
    model = problem.model
    ice = _identify_elementwise(_with_kind(problem, "ice"), settings, t_start)
    wind = problem.wind_index
    b = ice.blade - 1
    radius0 = float(_element_radii(problem.system)[b, ice.element - 1])
    i_m, i_r = 2 * b, 2 * b + 1
    sq, lin = np.zeros(problem.n_parameters), np.zeros(problem.n_parameters)
    sq[i_m] = 1.0
    lin[[i_r, *wind]] = 1.0
    th = np.zeros(problem.n_parameters)
    th[i_m] = np.sqrt(max(ice.added_mass_kg, 1.0) / model.mass_scale)
    th[i_r] = model.position(radius0)
    if wind:
        shift = np.clip((ice.wind_speed - problem.wind_speed) / MAX_WIND_SHIFT, -0.999, 0.999)
        th[wind] = MAX_WIND_SHIFT * np.arctanh(shift)
    free = np.array([i_m, i_r, *wind])
    best = levenberg_marquardt((problem, sq, lin, 0.0), th, free, settings.max_iterations)

    def finish(problem, best, iterations, evaluations) -> Identification:
        """Bounds, verdict and result at the fit ``best`` on ``problem``."""
        mass = float(model.mass_scale * best.theta[i_m] ** 2)
        radius = float(model.radius(best.theta[i_r]))
        x = best.theta.copy()
        x[i_m] = best.theta[i_m] ** 2
        fisher_x, _ = _fisher(problem, x, [i_m, i_r, *wind])
        # to physical units: m = scale x_m, r = r_h + (R - r_h) sigma(u)
        sig = (radius - model.hub_radius) / (model.tip_radius - model.hub_radius)
        to_phys = np.r_[model.mass_scale, (model.tip_radius - model.hub_radius) * sig * (1 - sig),
                        np.ones(len(wind))]
        fisher = fisher_x / np.outer(to_phys, to_phys)
        cov = _covariance(fisher)
        std = np.sqrt(np.maximum(np.diag(cov), 0.0))
        rel = np.r_[mass, radius, np.ones(len(wind))]
        moment = np.array([radius, mass])
        crb = {"magnitude": float(std[0]), "added_mass_kg": float(std[0]), "radius_m": float(std[1]),
               "mass_moment_kgm": float(np.sqrt(max(moment @ cov[:2, :2] @ moment, 0.0)))}
        if wind:
            crb["wind_speed"] = float(std[2]) * _wind_slope(problem, best.theta)
        p = problem.system.structure.elements
        outer = np.asarray(p.hub_radius)[b] + np.arange(1, model.n_elements + 1) * np.asarray(p.element_length)[b]
        element = int(min(np.searchsorted(outer, radius), model.n_elements - 1)) + 1
        converged, message = _verdict(best, problem, model.kind,
                                      f"blade {b + 1} at r = {radius:.2f} m (element {element})", settings.max_iterations)
        return Identification(
            fault=model.kind, blade=b + 1, element=element, magnitude_name=model.magnitude_name, magnitude=mass,
            mass_factor=None, added_mass_kg=mass, stiffness_fraction=None, cost=float(best.cost),
            expected_cost=_expected_cost(problem), iterations=iterations, simulations=evaluations + 1,
            jacobian_columns=ice.jacobian_columns, wall_s=time.perf_counter() - t_start, converged=converged,
            message=message, crb=crb,
            poorly_determined=_weak_combinations(fisher * np.outer(rel, rel),
                                                 ["mass", "radius"] + ["wind"] * len(wind)),
            localisation=ice.localisation, candidates=ice.candidates, signals=problem.signals,
            noise_std=ice.noise_std, window_s=(float(problem.t0), float(problem.t1)), radius_m=radius,
            mass_moment_kgm=mass * radius, wind_speed=_wind(problem, best.theta), history=best.history,
            localisation_window_s=ice.localisation_window_s)

    result = finish(problem, best, ice.iterations + best.iterations, ice.simulations + best.evaluations)
    return _refined_on(long, finish, result, (sq, lin, 0.0), best.theta, free, settings, short=problem)


#: fault kind -> how it is identified
_STRATEGIES = {"ice": _identify_elementwise, "stiffness": _identify_elementwise,
               "pitch-offset": _identify_pitch_offset, "point-mass": _identify_point_mass}


def _warn_if_multi_cpu() -> None:
    import warnings

    from ..errors import JaxrotorWarning

    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if jax.default_backend() == "cpu" and (cpus or 1) > 1:
        warnings.warn(SINGLE_CPU_NOTE, JaxrotorWarning, stacklevel=3)


def _settings(fault, signals, noise_std, **kw) -> IdentifySettings:
    """The :class:`IdentifySettings` of the Python API's arguments, checked."""
    return IdentifySettings(fault=fault, signals=signals if isinstance(signals, str) else ",".join(signals),
                            noise_std=noise_std if noise_std is None or isinstance(noise_std, str) else ",".join(
                                str(float(v)) for v in np.atleast_1d(noise_std)), **kw).validate()


def identify(measured, fault: str = "ice", *, signals=DEFAULT_SIGNALS, noise_std=None, onset: float | None = None,
             window: float = 10.0, refine_window: float | None = None, sample_rate: float = 10.0,
             sparsity: float = 1e-3, max_iterations: int = 20, fit_wind: bool = False, inflow: str = "record",
             turbine=None, case: Case | None = None, start_state=None, sources: dict | None = None) -> Identification:
    r"""Identify a blade fault from measured signals (module docstring).

    Args:
        measured: an ``xarray.Dataset`` or a netCDF file with OpenFAST channel names (as
            ``jaxrotor simulate`` writes it).
        fault: ``"ice"``, ``"stiffness"``, ``"pitch-offset"``, ``"point-mass"`` or
            ``"auto"`` (:data:`AUTO_KINDS`; the lowest cost wins, with an estimated inflow
            the lowest negative log-likelihood: :func:`_negative_log_likelihood`).
        signals: the channels to fit (names of :data:`CHANNELS`; a sequence or a
            comma-separated string).
        noise_std: sensor noise standard deviation, one for all or one per signal, in the
            channels' units (default: each channel's ``noise_std`` attribute, which
            ``simulate --noise`` writes, else :data:`DEFAULT_NOISE_STD`).
        onset: time the fault appears, s: the case runs intact up to it (default: the
            record's ``fault_onset`` attribute, else 0, the start of the run).
        window: the fitted span from the onset, s (the localisation: blade and element).
        refine_window: a longer span from the onset, s, on which the located fault's
            magnitude (and the wind) are refined last and the bounds computed: each of its
            solves carries only those parameters' tangents, so that 10 minutes of data cost
            about as much as the localisation's window with every tangent (default: the
            window).
        sample_rate: the fitted samples per second, Hz (the record's, decimated).
        sparsity: the L1 weight of the localisation, per fitted sample.
        max_iterations: Levenberg-Marquardt iterations per stage.
        fit_wind: identify the mean wind speed jointly (a :class:`jaxrotor.wind.ShiftedWind`
            of the case's field, from the case's speed); the result's ``wind_speed``.
        inflow: ``"record"``: the model's wind is the case's (steady, shear, the turbulence
            seed or ``.bts`` file of the record's attributes: a field known to the model);
            ``"estimated"``: a field nobody knows, replaced by the record's rotor-effective
            wind (:func:`rotor_effective_wind` of its ``RotSpeed``, ``GenTq`` and
            ``BldPitch``) under the case's shear; each signal's residual is then whitened
            by an autoregressive model of the model's residual (the intact model's to
            locate the fault, the fit's own to refine it: :data:`WHITENING_PASSES`;
            :func:`whitening_filter`), the bounds hold for it, and a fault must lower
            the intact cost by
            :data:`DETECTION_COST_DROP` to count as found. The mean wind is fitted too
            (``fit_wind`` on): a fault's own torque biases the estimate (a misaligned
            blade's mean torque is taken for wind).
        turbine: the turbine (default: the record's ``fst`` deck or the bundled WindPACT
            1.5 MW).
        case: the case the record was made in (default: the record's attributes, which
            ``jaxrotor simulate`` writes: wind speed, pitch, initial rpm, model, ...).
        start_state: the :class:`jaxrotor.system.SystemState` at the onset (default: the
            case's initial state run intact up to the onset).
        sources: setting name -> what the user typed (the CLI's flags), for messages.

    Returns:
        The :class:`Identification` (for ``"auto"``, of the kind with the lowest cost, or
        negative log-likelihood with an estimated inflow).

    Raises:
        InputError: an unknown channel, a record without a needed channel, with a NaN in
            it, or a time base that does not fit (the message names the field and the
            value).
    """
    t_start = time.perf_counter()
    settings = _settings(fault, signals, noise_std, onset=onset, window=window, refine_window=refine_window,
                         sample_rate=sample_rate, sparsity=sparsity, max_iterations=max_iterations,
                         fit_wind=fit_wind, inflow=inflow, sources=dict(sources or {}))
    ds, where = _load(measured)
    kinds = AUTO_KINDS if settings.fault == "auto" else (settings.fault,)
    problem = _setup(ds, where, kinds[0], settings, turbine, case, start_state)  # input checked first
    long = _refinement_problem(ds, where, problem, settings)
    _warn_if_multi_cpu()
    results = [_STRATEGIES[k](_with_kind(problem, k), settings, t_start,
                              long=None if long is None else _with_kind(long, k)) for k in kinds]
    score = _negative_log_likelihood if settings.inflow == "estimated" else (lambda r: r.cost)
    best = dataclasses.replace(min(results, key=score), inflow=settings.inflow)
    if len(results) > 1:
        what = "negative log-likelihoods" if settings.inflow == "estimated" else "costs"
        best = dataclasses.replace(best, iterations=sum(r.iterations for r in results),
                                   simulations=sum(r.simulations for r in results),
                                   wall_s=time.perf_counter() - t_start,
                                   message=best.message + f"; {what}: " + ", ".join(
                                       f"{r.fault} {score(r):.6g}" for r in results))
    return best


def _negative_log_likelihood(result: Identification) -> float:
    r"""$-\log L$ of a result's residual under its own noise model, up to a constant:
    $\text{cost} + n \sum_k \log s_k$ ($n$ samples of each of the $k$ signals, $s_k$ their
    innovations' scale). With an estimated inflow each final fit re-estimates its whitening
    filter on its own residual, which makes every cost about $\tfrac12 N$: what tells the
    fault kinds apart is how small the innovations are (the prediction-error criterion,
    Ljung 1999 ch. 7.3; an autoregressive filter with unit leading coefficient has unit
    Jacobian), so ``fault="auto"`` ranks by this, not by the cost."""
    scales = np.asarray(result.noise_std, float)
    n = 2.0 * result.expected_cost / scales.size
    return float(result.cost + n * np.sum(np.log(scales)))


def identification_problem(measured, fault: str = "ice", *, signals=DEFAULT_SIGNALS, noise_std=None,
                           onset: float | None = None, window: float = 10.0, sample_rate: float = 10.0,
                           fit_wind: bool = False, inflow: str = "record", turbine=None, case: Case | None = None,
                           start_state=None):
    """The least-squares problem :func:`identify` solves, for other optimisers (the
    benchmark's gradient-free baseline) and for checks.

    Args:
        measured: as :func:`identify`.
        fault: one kind of :data:`FAULT_MODELS`.
        signals: as :func:`identify`.
        noise_std: as :func:`identify`.
        onset: as :func:`identify`.
        window: as :func:`identify`.
        sample_rate: as :func:`identify`.
        fit_wind: as :func:`identify`.
        inflow: as :func:`identify`.
        turbine: as :func:`identify`.
        case: as :func:`identify`.
        start_state: as :func:`identify`.

    Returns:
        The problem: ``model_signals(problem, x)`` simulates parameters ``x`` (the
        :class:`FaultModel`'s, shape ``(B, n_parameters)``, then the wind shift with
        ``fit_wind``), ``problem.measured`` (n, k) and
        ``problem.noise`` (k,) are the fitted samples and their noise.

    Raises:
        InputError: as :func:`identify`.
    """
    settings = _settings(fault, signals, noise_std, onset=onset, window=window, sample_rate=sample_rate,
                         fit_wind=fit_wind, inflow=inflow)
    if settings.fault == "auto":
        raise check.InputError(f"identification_problem.fault: one kind ({', '.join(map(repr, FAULT_MODELS))}), "
                               "got 'auto'")
    ds, where = _load(measured)
    return _setup(ds, where, settings.fault, settings, turbine, case, start_state)
