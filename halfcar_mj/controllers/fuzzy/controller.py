"""The fuzzy controller's public classes: the rule base, the controller, the bank.

See :mod:`halfcar_mj.controllers.fuzzy` for the inference and what it
replicates of scikit-fuzzy.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from halfcar_mj._names import VEHICLES
from halfcar_mj.controllers.base import obs_layout
from halfcar_mj.controllers.fuzzy._kernel import (
    _controller_forces,
    _evaluate_array,
    _evaluate_scalar,
    controller_forces_many,
    pack,
)
from halfcar_mj.controllers.fuzzy._rules import (
    _EPS,
    DEFAULT_N_INPUT,
    DEFAULT_N_OUTPUT,
    ERROR_MODES,
    _centers,
    _frozen,
    _gaussmf,
    _label_name,
    _n_points,
    _positive,
    _rules,
    _show,
    _sigmas,
    _symmetric_linspace,
    _unimodal_peaks,
)
from halfcar_mj.errors import ParameterError

#: Argument types that take the scalar fast path of FuzzyPD.evaluate.
_SCALAR_TYPES = (float, int, np.float64)


class FuzzyPD:
    """Mamdani fuzzy PD inference on normalised inputs and output.

    Two inputs ``e`` and ``de`` and the output ``u`` live on [-1, 1]
    (dimensionless; the controller divides physical errors by its gains). Every
    term is a Gaussian ``exp(-(x - c)^2 / (2 sigma^2))`` sampled on a discrete
    universe; inference is min-AND, min-implication, max-aggregation and
    centroid defuzzification, computed exactly as scikit-fuzzy does (see the
    module docstring). ``FuzzyPD()`` is the seed paper's rule base.

    Parameters
    ----------
    input_centers : array_like of float, optional
        Centres of the input terms, shared by ``e`` and ``de``; an odd number
        ``2 m + 1 >= 3`` of strictly increasing values in [-1, 1]. Term ``k``
        (0-based) has label ``k - m``. Default ``linspace(-1, 1, 5)``, labels
        ``-2 ... +2``.
    input_sigma : float or array_like of float, optional
        Width(s) of the input Gaussians, >= 1e-9, one value for all terms or one per
        term. Default ``0.5 / sqrt(2 ln 2) * spacing`` (neighbours cross at
        0.5), with ``spacing`` the mean distance between centres: 0.2123305 for
        the default centres.
    output_centers : array_like of float, optional
        Centres of the output terms, same rules as ``input_centers``. Default
        ``linspace(-1, 1, 9)``, labels ``-4 ... +4``.
    output_sigma : float or array_like of float, optional
        Width(s) of the output Gaussians, default as for the inputs:
        0.1061652 for the default centres.
    n_input : int, optional
        Number of points of the discretised input universe on [-1, 1]
        (default :data:`DEFAULT_N_INPUT` = 201, a step of 0.01).
    n_output : int, optional
        Number of points of the discretised output universe on [-1, 1]
        (default :data:`DEFAULT_N_OUTPUT` = 201, a step of 0.01).
    rules : sequence of (int, int, int), optional
        Rows ``(e_label, de_label, u_label)``: "if e is e_label and de is
        de_label then u is u_label". Each antecedent pair may appear once;
        pairs may be missing. Default: ``u_label = -(e_label + de_label)`` for
        every pair, which for the default terms is the seed's table
        :data:`SEED_RULES`.

    Attributes
    ----------
    input_centers, output_centers : numpy.ndarray
        Term centres (read-only), normalised units.
    input_sigma, output_sigma : numpy.ndarray
        Per-term Gaussian widths (read-only), normalised units.
    input_universe, output_universe : numpy.ndarray
        The discretised universes on [-1, 1] the memberships are sampled on
        (read-only; exactly odd-symmetric versions of ``linspace(-1, 1, n)``).
    input_mf, output_mf : numpy.ndarray, shape (n_terms, n_points)
        The sampled membership functions (read-only).
    rules : tuple of (int, int, int)
        The rule rows ``(e_label, de_label, u_label)``.

    Raises
    ------
    ParameterError
        If an option is invalid.

    Notes
    -----
    :meth:`evaluate` is compiled with numba on first use (or loaded from
    numba's on-disk cache); the constructor triggers it so the first call in a
    simulation loop is already fast.
    """

    def __init__(
        self,
        *,
        input_centers: Any = None,
        input_sigma: Any = None,
        output_centers: Any = None,
        output_sigma: Any = None,
        n_input: int = DEFAULT_N_INPUT,
        n_output: int = DEFAULT_N_OUTPUT,
        rules: Any = None,
    ) -> None:
        if input_centers is None:
            in_c = _symmetric_linspace(5)
        else:
            in_c = _centers("input_centers", input_centers)
        if output_centers is None:
            out_c = _symmetric_linspace(9)
        else:
            out_c = _centers("output_centers", output_centers)
        in_s = _sigmas("input_sigma", input_sigma, in_c)
        out_s = _sigmas("output_sigma", output_sigma, out_c)
        n_in = _n_points("n_input", n_input)
        n_out = _n_points("n_output", n_output)
        half_in = in_c.size // 2
        half_out = out_c.size // 2
        self.rules: tuple[tuple[int, int, int], ...] = _rules(rules, half_in, half_out)

        self.input_centers = _frozen(in_c)
        self.input_sigma = _frozen(in_s)
        self.output_centers = _frozen(out_c)
        self.output_sigma = _frozen(out_s)
        self.input_universe = _frozen(_symmetric_linspace(n_in))
        self.output_universe = _frozen(_symmetric_linspace(n_out))
        self.input_mf = _frozen(
            np.array([_gaussmf(self.input_universe, c, s) for c, s in zip(in_c, in_s, strict=True)])
        )
        self.output_mf = _frozen(
            np.array(
                [_gaussmf(self.output_universe, c, s) for c, s in zip(out_c, out_s, strict=True)]
            )
        )
        # Same expression as numpy.interp's slope table.
        slopes = np.diff(self.output_mf, axis=1) / np.diff(self.output_universe)
        rule_idx = np.array(
            [(i + half_in, j + half_in, k + half_out) for i, j, k in self.rules], dtype=np.int64
        )
        self._half_in = half_in
        self._half_out = half_out
        self._fp, self._ip = pack(
            (self.input_universe, self.input_mf),
            rule_idx,
            (self.output_universe, self.output_mf, slopes, _unimodal_peaks(self.output_mf),
             out_c, out_s),
        )
        # Compile (or load from numba's cache) now rather than inside a loop.
        _evaluate_scalar(0.0, 0.0, self._fp, self._ip)
        _evaluate_array(np.zeros(1), np.zeros(1), np.empty(1), self._fp, self._ip)

    # ------------------------------------------------------------------ labels
    @property
    def input_labels(self) -> tuple[int, ...]:
        """Integer labels of the input terms, in centre order."""
        return tuple(range(-self._half_in, self._half_in + 1))

    @property
    def output_labels(self) -> tuple[int, ...]:
        """Integer labels of the output terms, in centre order."""
        return tuple(range(-self._half_out, self._half_out + 1))

    # -------------------------------------------------------------- evaluation
    def evaluate(self, e: Any, de: Any) -> Any:
        """Infer the normalised output for normalised inputs (numba path).

        Parameters
        ----------
        e, de : float or array_like of float
            Normalised error and error rate (dimensionless); broadcast against
            each other. Values outside [-1, 1] are clipped to it, as
            scikit-fuzzy does. NaN gives NaN.

        Returns
        -------
        float or numpy.ndarray
            Normalised output in [-1, 1] (dimensionless): a ``float`` when the
            broadcast shape is ``()``, else an array of that shape. Where no
            rule fires at all the result is 0 (scikit-fuzzy raises instead).
        """
        if type(e) in _SCALAR_TYPES and type(de) in _SCALAR_TYPES:
            return _evaluate_scalar(float(e), float(de), self._fp, self._ip)
        ea = np.asarray(e, dtype=np.float64)
        da = np.asarray(de, dtype=np.float64)
        if (
            ea.ndim == 1
            and ea.shape == da.shape
            and ea.flags.c_contiguous
            and da.flags.c_contiguous
        ):
            out = np.empty(ea.shape[0])
            _evaluate_array(ea, da, out, self._fp, self._ip)
            return out
        if ea.shape != da.shape:
            ea, da = np.broadcast_arrays(ea, da)
        out = np.empty(ea.shape)
        _evaluate_array(
            np.ascontiguousarray(ea).reshape(-1),
            np.ascontiguousarray(da).reshape(-1),
            out.reshape(-1),
            self._fp,
            self._ip,
        )
        if out.ndim == 0:
            return float(out)
        return out

    __call__ = evaluate

    def evaluate_numpy(self, e: Any, de: Any) -> Any:
        """Infer the normalised output with a plain numpy reference implementation.

        Slow (tens of microseconds per point); it exists to cross-check
        :meth:`evaluate`. It follows scikit-fuzzy's steps literally with
        ``numpy.interp``, ``numpy.union1d`` and a vectorised centroid.

        Parameters
        ----------
        e, de : float or array_like of float
            Normalised error and error rate (dimensionless), broadcast.

        Returns
        -------
        float or numpy.ndarray
            Normalised output (dimensionless), as for :meth:`evaluate`.
        """
        ea, da = np.broadcast_arrays(
            np.asarray(e, dtype=np.float64), np.asarray(de, dtype=np.float64)
        )
        out = np.empty(ea.shape)
        flat = out.reshape(-1)
        for k, (x, y) in enumerate(zip(ea.reshape(-1), da.reshape(-1), strict=True)):
            flat[k] = self._infer_numpy(float(x), float(y))
        if out.ndim == 0:
            return float(out)
        return out

    def _infer_numpy(self, e: float, de: float) -> float:
        if math.isnan(e) or math.isnan(de):
            return math.nan
        uin, uout = self.input_universe, self.output_universe
        e = min(max(e, uin[0]), uin[-1])
        de = min(max(de, uin[0]), uin[-1])
        mu_e = np.array([np.interp(e, uin, mf, left=0.0, right=0.0) for mf in self.input_mf])
        mu_de = np.array([np.interp(de, uin, mf, left=0.0, right=0.0) for mf in self.input_mf])
        cuts: dict[int, float] = {}
        for i, j, k in self.rules:
            w = min(mu_e[i + self._half_in], mu_de[j + self._half_in])
            cuts[k + self._half_out] = max(cuts.get(k + self._half_out, 0.0), w)
        points = []
        for t, c in cuts.items():
            mf = self.output_mf[t]
            above = mf > c if c == 0.0 else mf >= c
            idx = np.nonzero(np.diff(above))[0]
            points.append(
                uout[idx] + (c - mf[idx]) * (uout[idx + 1] - uout[idx]) / (mf[idx + 1] - mf[idx])
            )
        grid = np.union1d(uout, np.concatenate(points))
        agg = np.zeros_like(grid)
        for t, c in cuts.items():
            np.maximum(
                agg,
                np.minimum(c, np.interp(grid, uout, self.output_mf[t], left=0.0, right=0.0)),
                out=agg,
            )
        x1, x2, y1, y2 = grid[:-1], grid[1:], agg[:-1], agg[1:]
        dx = x2 - x1
        keep = ~(((y1 == 0.0) & (y2 == 0.0)) | (dx == 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            moment = np.where(
                y1 == y2,
                0.5 * (x1 + x2),
                np.where(
                    y1 == 0.0,
                    2.0 / 3.0 * dx + x1,
                    np.where(
                        y2 == 0.0,
                        1.0 / 3.0 * dx + x1,
                        (2.0 / 3.0 * dx * (y2 + 0.5 * y1)) / (y1 + y2) + x1,
                    ),
                ),
            )
        area = 0.5 * dx * (y1 + y2)
        area = np.where(keep, area, 0.0)
        moment = np.where(keep, moment, 0.0)
        return float(np.sum(moment * area) / max(float(np.sum(area)), _EPS))

    # -------------------------------------------------------------- skfuzzy
    def to_skfuzzy(self) -> Any:
        """Build the same system with scikit-fuzzy.

        Returns
        -------
        skfuzzy.control.ControlSystem
            Antecedents ``'e'`` and ``'de'`` on :attr:`input_universe`,
            consequent ``'u'`` on :attr:`output_universe` (centroid), terms
            named ``'-2'``, ``'-1'``, ``'0'``, ``'+1'``, ... with
            ``skfuzzy.gaussmf`` memberships, and one rule per row of
            :attr:`rules`. Run it with
            ``skfuzzy.control.ControlSystemSimulation`` (default
            ``clip_to_bounds=True``) to get what :meth:`evaluate` returns.
        """
        # lazy: scikit-fuzzy (and networkx under it) serves this cross-check only
        import skfuzzy
        from skfuzzy import control

        e = control.Antecedent(np.array(self.input_universe), "e")
        de = control.Antecedent(np.array(self.input_universe), "de")
        u = control.Consequent(np.array(self.output_universe), "u", defuzzify_method="centroid")
        for label, c, s in zip(
            self.input_labels, self.input_centers, self.input_sigma, strict=True
        ):
            e[_label_name(label)] = skfuzzy.gaussmf(e.universe, c, s)
            de[_label_name(label)] = skfuzzy.gaussmf(de.universe, c, s)
        for label, c, s in zip(
            self.output_labels, self.output_centers, self.output_sigma, strict=True
        ):
            u[_label_name(label)] = skfuzzy.gaussmf(u.universe, c, s)
        rules = [
            control.Rule(
                e[_label_name(i)] & de[_label_name(j)],
                u[_label_name(k)],
                label=f"e{_label_name(i)}_de{_label_name(j)}",
            )
            for i, j, k in self.rules
        ]
        return control.ControlSystem(rules)

    # ---------------------------------------------------------------- misc
    def settings(self) -> dict:
        """Return the options as a JSON-serialisable dict (``FuzzyPD(**settings)`` rebuilds it).

        Returns
        -------
        dict
            Keys ``input_centers``, ``input_sigma``, ``output_centers``,
            ``output_sigma`` (lists of float), ``n_input``, ``n_output`` (int)
            and ``rules`` (list of ``[e_label, de_label, u_label]``).
        """
        return {
            "input_centers": [float(v) for v in self.input_centers],
            "input_sigma": [float(v) for v in self.input_sigma],
            "output_centers": [float(v) for v in self.output_centers],
            "output_sigma": [float(v) for v in self.output_sigma],
            "n_input": int(self.input_universe.size),
            "n_output": int(self.output_universe.size),
            "rules": [list(row) for row in self.rules],
        }

    def __repr__(self) -> str:
        return (
            f"FuzzyPD({self.input_centers.size} input terms, {self.output_centers.size} output "
            f"terms, {len(self.rules)} rules, n_input={self.input_universe.size}, "
            f"n_output={self.output_universe.size})"
        )


class FuzzyPDController:
    """The seed's fuzzy PD controller: one :class:`FuzzyPD` rule base per actuator.

    For actuator ``i`` (one per corner of any vehicle) the force is
    ``u_i = force_scale * fis.evaluate(e_i / e_scale, de_i / de_scale)``, with
    ``e_i`` and ``de_i`` picked from the observation by ``error``. A positive
    force pushes the body up; a body that is high and rising (positive
    ``e``, ``de``) gets a negative force.

    Parameters
    ----------
    error : {"corner", "suspension"}, optional
        What the error is. ``"corner"`` (default): ``e_i`` is the body-corner
        displacement from equilibrium (m; pitch car ``z_sf`` / ``z_sr``) and
        ``de_i`` the corner velocity (m/s; ``x5`` / ``x6``). ``"suspension"``:
        ``e_i`` is the suspension deflection (m; ``x1`` / ``x2``) and ``de_i``
        its rate (m/s; ``x5 - x7`` / ``x6 - x8``).
    e_scale : float, optional
        Error that maps to normalised input 1, in m (default 0.05).
    de_scale : float, optional
        Error rate that maps to normalised input 1, in m/s (default 0.5).
    force_scale : float, optional
        Force for normalised output 1, in N (default 3000.0).
    fis : FuzzyPD or None, optional
        The inference system; default ``FuzzyPD()`` (the seed's rule base).
    params : vehicle parameters, optional
        The vehicle (its corners); the seed's pitch car when omitted.

    Attributes
    ----------
    name : str
        ``"fuzzy"``.
    fis : FuzzyPD
        The inference system used for every actuator.

    Raises
    ------
    ParameterError
        If an option is invalid.
    """

    name = "fuzzy"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(
        self,
        *,
        error: str = "corner",
        e_scale: float = 0.05,
        de_scale: float = 0.5,
        force_scale: float = 3000.0,
        fis: FuzzyPD | None = None,
        params: Any = None,
    ) -> None:
        if not isinstance(error, str) or error not in ERROR_MODES:
            raise ParameterError(f"error must be 'corner' or 'suspension', got {_show(error)}")
        self.error = error
        self.e_scale = _positive("e_scale", e_scale, "m")
        self.de_scale = _positive("de_scale", de_scale, "m/s")
        self.force_scale = _positive("force_scale", force_scale, "N")
        if fis is None:
            fis = FuzzyPD()
        elif not isinstance(fis, FuzzyPD):
            raise ParameterError(f"fis must be a FuzzyPD or None, got {_show(fis)}")
        self.fis = fis
        ol = obs_layout(params)
        index = np.arange(ol.size)
        e_sl, de_sl = (ol.corner_z, ol.corner_v) if error == "corner" else (
            ol.travel, ol.travel_rate)
        self._e_idx = _frozen(index[e_sl].astype(np.int64))
        self._de_idx = _frozen(index[de_sl].astype(np.int64))
        self._scales = _frozen(
            np.array([1.0 / self.e_scale, 1.0 / self.de_scale, self.force_scale]))
        self._fpack, self._ipack = fis._fp, fis._ip
        # Compile (or load from cache) for writable and read-only observations.
        obs = np.zeros(ol.size)
        self(obs)
        obs.flags.writeable = False
        self(obs)

    def reset(self) -> None:
        """Forget internal state before a new run (this controller has none)."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Return the commanded forces in N, one per actuator.

        Parameters
        ----------
        obs : numpy.ndarray, shape (ObsLayout.size,)
            Observation as laid out in :mod:`halfcar_mj.controllers.base`
            (float64; not validated here).

        Returns
        -------
        numpy.ndarray, shape (n_c,)
            Force per actuator in N, a new array; positive pushes the body up.
        """
        return _controller_forces(obs, self._e_idx, self._de_idx, self._scales, self._fpack,
                                  self._ipack)

    def settings(self) -> dict:
        """Return the options as a JSON-serialisable dict.

        Returns
        -------
        dict
            ``error``, ``e_scale`` (m), ``de_scale`` (m/s), ``force_scale`` (N)
            and ``fis`` (:meth:`FuzzyPD.settings`).
        """
        return {
            "error": self.error,
            "e_scale": self.e_scale,
            "de_scale": self.de_scale,
            "force_scale": self.force_scale,
            "fis": self.fis.settings(),
        }


def batchable(ctrl: Any) -> bool:
    """True when ``ctrl`` is a plain :class:`FuzzyPDController` (not a subclass overriding
    its call), so that :class:`FuzzyBank` computes exactly what ``ctrl(obs)`` would.

    Parameters
    ----------
    ctrl : object
        A controller.
    """
    return isinstance(ctrl, FuzzyPDController) and (
        type(ctrl).__call__ is FuzzyPDController.__call__)


class FuzzyBank:
    """Many :class:`FuzzyPDController` that share one rule base, in one compiled call.

    Parameters
    ----------
    ctrls : sequence of FuzzyPDController
        Controllers with equal rule bases (:meth:`key`), one per car; their
        scales and error modes may differ.

    Raises
    ------
    ParameterError
        If the rule bases differ.
    """

    def __init__(self, ctrls) -> None:
        ctrls = list(ctrls)
        if not ctrls or len({self.key(c) for c in ctrls}) != 1:
            raise ParameterError("FuzzyBank needs >= 1 controllers with one rule base")
        self._e_idx = np.stack([c._e_idx for c in ctrls])
        self._de_idx = np.stack([c._de_idx for c in ctrls])
        self._scales = np.stack([c._scales for c in ctrls])
        self._fpack, self._ipack = ctrls[0]._fpack, ctrls[0]._ipack

    @staticmethod
    def key(ctrl: FuzzyPDController) -> tuple[bytes, bytes]:
        """The identity of a controller's rule base (controllers with equal keys batch).

        Parameters
        ----------
        ctrl : FuzzyPDController
        """
        return ctrl._fpack.tobytes(), ctrl._ipack.tobytes()

    def __call__(self, obs: np.ndarray, out: np.ndarray) -> None:
        """Write the forces (N) of every car into ``out``.

        Parameters
        ----------
        obs : numpy.ndarray, shape (n_cars, ObsLayout.size)
            One observation per car (float64).
        out : numpy.ndarray, shape (n_cars, n_c)
            Force per car and actuator, N (written).
        """
        controller_forces_many(obs, self._e_idx, self._de_idx, self._scales, self._fpack,
                                self._ipack, out)

    @property
    def kernel(self):
        """The compiled evaluation ``kernel(obs, *args, out)`` (numba; see :attr:`args`)."""
        return controller_forces_many

    @property
    def args(self) -> tuple[np.ndarray, ...]:
        """The arrays :attr:`kernel` takes between ``obs`` and ``out``."""
        return self._e_idx, self._de_idx, self._scales, self._fpack, self._ipack
