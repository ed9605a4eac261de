"""
One gear pair, analysed: the entry point shared by the report and the response surface.

:class:`GearPairAnalysis` applies the ratio-identity choice once, builds (and caches) the
model, modes and diagonalised receptances of each flank, and evaluates the steady state
over (speeds x torques) from the two building blocks of :mod:`response`
(docs/theory.md sections 7 and 8).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import flank_of
from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.dynamics import config as cfg
from hypoid_ros.dynamics import contact
from hypoid_ros.dynamics import excitation as exc
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics import modes as mds
from hypoid_ros.dynamics import response as rsp
import numpy as np


class GearPairAnalysis:
    """
    Models, modes and steady-state response of one gear pair.

    :param config: a :class:`~hypoid_ros.dynamics.config.GearPairConfig`, or a path to a
        gear pair YAML file, or None for the package's example pair.
    :param dof_model: '14dof', '10dof' or '2dof' (default: the file's ``options``).
    :param damping_model: 'element' or 'modal' (default: the file's ``assumed`` block).
    :param excitation: an :class:`~hypoid_ros.dynamics.excitation.Excitation` (default:
        the file's series).
    :param warn: issue :class:`~hypoid_ros.dynamics.geometry.RatioIdentityWarning`.
    """

    def __init__(self, config=None, dof_model=None, damping_model=None, excitation=None,
                 warn=True):
        if config is None or not isinstance(config, cfg.GearPairConfig):
            config = cfg.load_gear_pair(config)
        self.source_config = config
        self.config, self.ratio = geo.resolve_ratio_identity(config, warn=warn)
        self.dof_model = dof_model or config.dof_model
        self.damping_model = damping_model or config.damping_model
        self.excitation = (exc.excitation_from_config(self.config) if excitation is None
                           else excitation)
        self._models = {}
        self._responses = {}
        self._modes = {}
        self._critical = {}

    @property
    def pinion_teeth(self):
        """z_p."""
        return self.config.pinion.teeth

    @property
    def floor_force(self):
        """Light-load reference force (N): a fraction of F_bar at the load torque (8.3)."""
        return (self.config.light_load_floor_fraction
                * float(geo.static_mesh_force(self.config, self.config.load_torque_n_m)))

    def model(self, flank=geo.FLANK_DRIVE):
        """Return the :class:`~hypoid_ros.dynamics.model.LinearModel` of ``flank`` (cached)."""
        if flank not in self._models:
            self._models[flank] = mdl.build_model(self.config, flank, self.dof_model,
                                                  self.damping_model)
        return self._models[flank]

    def response(self, flank=geo.FLANK_DRIVE):
        """Return the stationary (Omega = 0) diagonalised receptances of ``flank`` (7.3)."""
        if flank not in self._responses:
            self._responses[flank] = rsp.frequency_response(self.model(flank))
        return self._responses[flank]

    def modes(self, flank=geo.FLANK_DRIVE):
        """Return the mass-normalised elastic modes of ``flank`` (cached), theory 5.1."""
        if flank not in self._modes:
            self._modes[flank] = mds.modes(self.model(flank))
        return self._modes[flank]

    def static_force(self, torque_n_m):
        """Return the static mesh force F_bar (N) for pinion torque(s), theory eq. 3.6."""
        return geo.static_mesh_force(self.config, torque_n_m)

    def critical_speeds(self, speed_range_rpm=(0.0, 10000.0), harmonics=None,
                        flank=geo.FLANK_DRIVE, min_mesh_energy_fraction=0.0):
        """
        List critical pinion speeds of ``flank`` at the Campbell intersections (theory 5.4).

        Each carries its flank and the mode's own damping ratio at that speed; harmonics
        default to the excitation's. ``flank`` may also be a tuple of flanks (the lists
        are merged in speed order). Cached per arguments.
        """
        orders = tuple(int(h) for h in (self.excitation.orders if harmonics is None
                                        else harmonics))
        flanks = (flank,) if isinstance(flank, str) else tuple(flank)
        items = []
        for name in flanks:
            key = (tuple(speed_range_rpm), orders, name, float(min_mesh_energy_fraction))
            if key not in self._critical:
                self._critical[key] = tuple(mds.campbell_critical_speeds(
                    self.model(name), self.pinion_teeth, speed_range_rpm, orders,
                    min_mesh_energy_fraction))
            items.extend(self._critical[key])
        return sorted(items, key=lambda item: item.speed_rpm)

    def response_at(self, speeds_rad_s, flank=geo.FLANK_DRIVE):
        """
        Return the receptances that serve ``flank`` at these pinion speeds (theory 7.3, 4.8).

        With gyroscopic terms (14dof) one decomposition per speed; otherwise the cached
        stationary one serves every speed.
        """
        return rsp.response_at(self.model(flank), speeds_rad_s, self.response(flank))

    def harmonics(self, speeds_rad_s, flank=geo.FLANK_DRIVE, response=None):
        """
        Compute mesh and bearing force harmonics over pinion speeds (theory 7.4, 7.5).

        ``response``: :meth:`response_at` these speeds, to share (solved when None).
        """
        response = self.response_at(speeds_rad_s, flank) if response is None else response
        return rsp.mesh_force_harmonics(self.model(flank), self.excitation, speeds_rad_s,
                                        response)

    def contact_harmonics(self, speeds_rad_s, flank=geo.FLANK_DRIVE, response=None):
        """
        Mesh-force harmonics of the physical mesh law while contact holds (theory 13.8).

        The response surface's contact values: they keep the parametric product that
        :meth:`harmonics` (the linearisation of section 7) drops. ``response`` as there.
        """
        response = self.response_at(speeds_rad_s, flank) if response is None else response
        return contact.contact_harmonics(self.model(flank), self.excitation, speeds_rad_s,
                                         stationary=self.response(flank), response=response)

    def steady_state(self, speeds_rad_s, torques_n_m, n_phase=None):
        """
        Evaluate the steady state over the grid speeds x torques (theory section 8).

        :param speeds_rad_s: pinion speeds (rad/s), any sign.
        :param torques_n_m: pinion torques (N m), any sign; the flank follows the sign of
            torque relative to speed (theory 3.3).
        :returns: :class:`~hypoid_ros.dynamics.response.SteadyState`.
        """
        speeds = np.atleast_1d(np.asarray(speeds_rad_s, dtype=float))
        torques = np.atleast_1d(np.asarray(torques_n_m, dtype=float))
        flank = np.asarray(flank_of(speeds[:, None], torques[None, :]))
        flank = np.broadcast_to(flank, (len(speeds), len(torques)))
        static = np.broadcast_to(self.static_force(torques)[None, :], flank.shape)
        needed = {geo.FLANK_DRIVE} if (flank == geo.FLANK_NONE).any() else set()
        needed |= set(np.unique(flank)) - {geo.FLANK_NONE}
        by_flank = {name: self.harmonics(speeds, name) for name in sorted(needed)}
        return rsp.steady_state(by_flank, torques, static, flank, self.floor_force,
                                self.config, n_phase=n_phase)

    def kv(self, speeds_rpm, torque_n_m=None):
        """Compute K_v at pinion speeds in rpm and one torque (default: the load torque)."""
        torque = self.config.load_torque_n_m if torque_n_m is None else torque_n_m
        result = self.steady_state(np.asarray(speeds_rpm, dtype=float) * RPM, [torque])
        return result.kv[:, 0]
