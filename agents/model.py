"""A trained policy as the planners use it: the numpy network, its export and loading, the checks that
it fits a problem, and the observation it is fed.

A leaf of ``agents``: training (:mod:`agents.train`) and the learned planners
(:mod:`agents.planners.policy`, :mod:`agents.planners.policy_search`) both import it, and it imports
neither (only gsj_env, :mod:`agents.errors`, :mod:`agents.metadata` and :mod:`agents.observer`;
stable-baselines3 and torch only inside :func:`export_numpy` and :func:`load_policy`, for a zip without its
``.npz``).

The network runs in numpy (:class:`NumpyPolicy`): one forward pass of the small MLPs shipped here is
several times cheaper than torch's per-call overhead for one observation (``benchmarks/bench_policy.py``,
``benchmarks/README.md``). The weights come from ``model.npz`` written beside the SB3 zip at training
time, or, for a zip without one (e.g. trained by rl-baselines3-zoo), from the zip itself.
``tests/agents/test_policy.py`` checks that numpy and torch give the same action.

A model is refused with :class:`~agents.errors.ModelMismatch` (one line on the command line) when it was
trained for another chain, an observation layout this gsj_env does not build (``gsj_env.observation.
LAYOUTS``; the model's JSON names its ``obs_version``, and the observation probe :func:`observation_probe`)
or another observation size. A model trained on a distribution of arms (``env_kwargs["arms"]`` in its
JSON, observation version 2) is not tied to one chain: :func:`multi_arm`.
"""

from __future__ import annotations

import os
import zipfile
from importlib import resources

import numpy as np

import gsj_env
from gsj_core import Chain
from gsj_core.atomic import atomic_path
from gsj_env import Problem
from gsj_env.chainconsts import chain_key
from gsj_env.observation import LAYOUTS

from .errors import ModelMismatch, UserError
from .metadata import read_metadata
from .model_checks import check_model_chain, check_model_probe
from .observer import Observer

__all__ = ["NumpyPolicy", "ACTIVATIONS", "DEFAULT_MODEL", "default_model_path", "npz_path", "export_numpy",
           "load_policy", "check_model", "observation_probe", "chain_dict",
           "model_obs_version", "multi_arm", "ARMS_MODEL", "shipped_model_paths", "ModelSet"]

#: the shipped model (agents/models/), trained by the command in docs/training.md
DEFAULT_MODEL = "tunnelreach_ppo.zip"
#: the shipped policy for arms other than the one DEFAULT_MODEL was trained for (one policy for n = 4..16,
#: observation version 2; docs/training.md), used when that file is shipped
ARMS_MODEL = "tunnelreach_ppo_arms.zip"

#: activation name -> numpy function (the torch modules of :data:`_TORCH_NAMES`)
ACTIVATIONS = {
    "tanh": np.tanh,
    "relu": lambda x: np.maximum(x, 0.0),
    "elu": lambda x: np.where(x > 0, x, np.expm1(np.minimum(x, 0.0))),
    "leaky_relu": lambda x: np.where(x > 0, x, 0.01 * x),
    "silu": lambda x: x / (1.0 + np.exp(-x)),
    "identity": lambda x: x,
}
_TORCH_NAMES = {"Tanh": "tanh", "ReLU": "relu", "ELU": "elu", "LeakyReLU": "leaky_relu", "SiLU": "silu",
                "Identity": "identity"}


def _first_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else "no detail"


def default_model_path() -> str:
    """Path of the shipped policy.

    Returns
    -------
    str
        ``agents/models/tunnelreach_ppo.zip`` inside the installed package.
    """
    return str(resources.files("agents").joinpath("models", DEFAULT_MODEL))


def shipped_model_paths() -> list:
    """The shipped policies in the order the planners try them: :data:`DEFAULT_MODEL` (the paper's arm),
    then :data:`ARMS_MODEL` (any other arm) when it is shipped.

    Returns
    -------
    list of str
    """
    out = [default_model_path()]
    arms = str(resources.files("agents").joinpath("models", ARMS_MODEL))
    if os.path.isfile(arms) or os.path.isfile(npz_path(arms)):
        out.append(arms)
    return out


def npz_path(model_path: str) -> str:
    """The numpy export beside an SB3 zip.

    Parameters
    ----------
    model_path : str
        ``model.zip`` (or a path without the ``.zip`` extension).

    Returns
    -------
    str
        ``model.npz``.
    """
    root, ext = os.path.splitext(model_path)
    return (root if ext == ".zip" else model_path) + ".npz"


class NumpyPolicy:
    """The actor (and critic) of an SB3 ``MlpPolicy`` as numpy arrays.

    All arrays are float64 (the torch network is float32: the actions agree to about 1e-6).

    Parameters
    ----------
    pi : list of (array_like, array_like)
        Hidden layers of the actor, each (W (out, in), b (out,)).
    action : (array_like, array_like)
        (W, b) of the actor's mean head.
    vf : list of (array_like, array_like)
        Hidden layers of the critic.
    value : (array_like, array_like)
        (W, b) of the critic's head (one output).
    log_std : array_like
        (act_dim,) log standard deviation of the Gaussian.
    activation : str
        A name of :data:`ACTIVATIONS`.
    low, high : array_like
        (act_dim,) action bounds.
    meta : dict, optional
        The model's metadata (``model.json``, see :func:`agents.train.model_metadata`).

    Raises
    ------
    ModelMismatch
        For an activation not in :data:`ACTIVATIONS`.
    """

    def __init__(self, pi, action, vf, value, log_std, activation: str, low, high, meta: dict | None = None):
        if activation not in ACTIVATIONS:
            raise ModelMismatch(f"activation {activation!r} not supported (known: {', '.join(ACTIVATIONS)})")
        self.pi = [(np.asarray(W, float), np.asarray(b, float)) for W, b in pi]
        self.action = (np.asarray(action[0], float), np.asarray(action[1], float))
        self.vf = [(np.asarray(W, float), np.asarray(b, float)) for W, b in vf]
        self.value_head = (np.asarray(value[0], float), np.asarray(value[1], float))
        self.log_std = np.asarray(log_std, float)
        self.activation = activation
        self._act = ACTIVATIONS[activation]
        self.low = np.asarray(low, float)
        self.high = np.asarray(high, float)
        self.meta = dict(meta or {})
        #: set by :func:`check_model` once the observation probe matched (checked once per loaded model)
        self.probe_checked = False
        # transposed copies: x @ W.T is one call per layer for (d,) and (K, d) inputs alike
        self._piT = [(W.T.copy(), b) for W, b in self.pi]
        self._vfT = [(W.T.copy(), b) for W, b in self.vf]
        self._aT = (self.action[0].T.copy(), self.action[1])
        self._vT = (self.value_head[0].T.copy(), self.value_head[1])

    @property
    def obs_dim(self) -> int:
        """Size of the observation the network takes."""
        first = self.pi[0][0] if self.pi else self.action[0]
        return int(first.shape[1])

    @property
    def act_dim(self) -> int:
        """Size of the action."""
        return int(self.action[0].shape[0])

    @property
    def std(self) -> np.ndarray:
        """(act_dim,) standard deviation of the Gaussian, ``exp(log_std)``."""
        return np.exp(self.log_std)

    def _check(self, obs):
        x = np.asarray(obs, dtype=float)
        if x.shape[-1] != self.obs_dim:
            raise ModelMismatch(f"observation of size {x.shape[-1]}, the model expects {self.obs_dim}")
        return x

    def mean(self, obs) -> np.ndarray:
        """The unclipped Gaussian mean.

        Parameters
        ----------
        obs : array_like
            (d,) or (K, d) observations.

        Returns
        -------
        numpy.ndarray
            (act_dim,) or (K, act_dim).
        """
        x = self._check(obs)
        for WT, b in self._piT:
            x = self._act(x @ WT + b)
        WT, b = self._aT
        return x @ WT + b

    def act(self, obs) -> np.ndarray:
        """The deterministic action (SB3 ``predict(deterministic=True)``): the mean clipped to the bounds.

        Parameters
        ----------
        obs : array_like
            (d,) or (K, d) observations.

        Returns
        -------
        numpy.ndarray
            (act_dim,) or (K, act_dim), within [low, high].
        """
        return np.clip(self.mean(obs), self.low, self.high)

    def value(self, obs) -> np.ndarray:
        """The critic's V(s).

        Parameters
        ----------
        obs : array_like
            (d,) or (K, d) observations.

        Returns
        -------
        numpy.ndarray
            Shape () or (K,).
        """
        x = self._check(obs)
        for WT, b in self._vfT:
            x = self._act(x @ WT + b)
        WT, b = self._vT
        return (x @ WT + b)[..., 0]

    # ------------------------------------------------------------------ io
    def save(self, path: str) -> str:
        """Write the weights as an ``.npz`` (float32, torch's own precision: exact).

        Parameters
        ----------
        path : str
            The file to write.

        Returns
        -------
        str
            ``path``.
        """
        arrays = {"log_std": self.log_std, "low": self.low, "high": self.high,
                  "action_W": self.action[0], "action_b": self.action[1],
                  "value_W": self.value_head[0], "value_b": self.value_head[1]}
        for k, (W, b) in enumerate(self.pi):
            arrays[f"pi{k}_W"], arrays[f"pi{k}_b"] = W, b
        for k, (W, b) in enumerate(self.vf):
            arrays[f"vf{k}_W"], arrays[f"vf{k}_b"] = W, b
        arrays = {k: v.astype(np.float32) for k, v in arrays.items()}
        arrays["activation"] = np.array(self.activation)
        with atomic_path(path) as tmp:          # never a half-written .npz that then loads
            np.savez(tmp, **arrays)
        return path

    @classmethod
    def load_npz(cls, path: str, meta: dict | None = None) -> "NumpyPolicy":
        """Read an export written by :meth:`save`.

        Parameters
        ----------
        path : str
            The ``.npz`` file.
        meta : dict, optional
            The model's metadata.

        Returns
        -------
        NumpyPolicy

        Raises
        ------
        ModelMismatch
            When the file lacks one of the arrays :meth:`save` writes.
        UserError
            When the file cannot be read (truncated, corrupt, not an ``.npz``), naming it.
        """
        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:   # truncated, corrupt, not an npz
            raise UserError(f"model file {path}: unreadable, truncated or not a numpy .npz "
                            f"({type(exc).__name__}: {_first_line(exc)})") from None
        try:
            pi = [(d[f"pi{k}_W"], d[f"pi{k}_b"]) for k in range(sum(1 for x in d if x.startswith("pi") and x.endswith("_W")))]
            vf = [(d[f"vf{k}_W"], d[f"vf{k}_b"]) for k in range(sum(1 for x in d if x.startswith("vf") and x.endswith("_W")))]
            return cls(pi, (d["action_W"], d["action_b"]), vf, (d["value_W"], d["value_b"]), d["log_std"],
                       str(d["activation"]), d["low"], d["high"], meta)
        except KeyError as exc:
            raise ModelMismatch(f"{path}: not a gsj policy export (missing {exc})") from None

    @classmethod
    def from_sb3(cls, model, meta: dict | None = None) -> "NumpyPolicy":
        """The numpy copy of a loaded SB3 PPO.

        Parameters
        ----------
        model : stable_baselines3.PPO or stable_baselines3.common.policies.ActorCriticPolicy
            An ``MlpPolicy`` with a Box action space and no gSDE (the PPO or its ``policy``).
        meta : dict, optional
            The model's metadata.

        Returns
        -------
        NumpyPolicy

        Raises
        ------
        ModelMismatch
            For gSDE, layers other than Linear and the activations of :data:`ACTIVATIONS`, mixed
            activations, or a features extractor other than ``FlattenExtractor``.
        """
        from stable_baselines3.common.base_class import BaseAlgorithm

        policy = model.policy if isinstance(model, BaseAlgorithm) else model
        if policy.use_sde:
            raise ModelMismatch("gSDE policies are not supported by the numpy policy")
        ext = policy.mlp_extractor

        def layers(seq):
            out, act = [], None
            for m in seq:
                name = type(m).__name__
                if name == "Linear":
                    out.append((m.weight.detach().cpu().double().numpy(), m.bias.detach().cpu().double().numpy()))
                elif name in _TORCH_NAMES:
                    a = _TORCH_NAMES[name]
                    if act not in (None, a):
                        raise ModelMismatch(f"mixed activations ({act}, {a}) are not supported")
                    act = a
                else:
                    raise ModelMismatch(f"layer {name} not supported by the numpy policy")
            return out, act

        pi, act_pi = layers(ext.policy_net)
        vf, act_vf = layers(ext.value_net)
        act = act_pi or act_vf or "identity"
        if act_vf not in (None, act):
            raise ModelMismatch(f"actor ({act}) and critic ({act_vf}) activations differ")
        feat = type(policy.features_extractor).__name__
        if feat != "FlattenExtractor":
            raise ModelMismatch(f"features extractor {feat} not supported (MlpPolicy's FlattenExtractor only)")
        space = policy.action_space
        an, vn = policy.action_net, policy.value_net
        return cls(pi, (an.weight.detach().double().numpy(), an.bias.detach().double().numpy()), vf,
                   (vn.weight.detach().double().numpy(), vn.bias.detach().double().numpy()),
                   policy.log_std.detach().double().numpy(), act, space.low, space.high, meta)


def export_numpy(model_path: str) -> str:
    """Write ``model.npz`` (the numpy weights) beside an SB3 ``model.zip``.

    Parameters
    ----------
    model_path : str
        The SB3 zip.

    Returns
    -------
    str
        The path of the written ``.npz`` (:func:`npz_path`).
    """
    from stable_baselines3 import PPO

    model = PPO.load(model_path, device="cpu")
    return NumpyPolicy.from_sb3(model).save(npz_path(model_path))


def load_policy(model_path: str | None = None) -> NumpyPolicy:
    """The numpy policy of a model file with its metadata.

    Parameters
    ----------
    model_path : str or os.PathLike, optional
        An SB3 zip (its ``.npz`` and ``.json`` beside it are used when present); default the shipped
        model (:func:`default_model_path`).

    Returns
    -------
    NumpyPolicy
        With ``meta`` the JSON beside the zip (``path`` added); for a zip without one, the observation
        and action shapes read from the zip.

    Raises
    ------
    FileNotFoundError
        When neither the zip nor its ``.npz`` exists.
    ModelMismatch
        For unreadable metadata or a network the numpy policy cannot run.
    UserError
        For a model file (zip or ``.npz``) that cannot be read, naming it.
    """
    path = model_path or default_model_path()
    path = os.fspath(path)
    npz = npz_path(path)
    if not os.path.isfile(path) and not os.path.isfile(npz):
        raise FileNotFoundError(2, "no such model file", path)
    try:
        meta = read_metadata(path) or {}          # the JSON beside the zip, as gsj train writes it
    except UserError as exc:
        raise ModelMismatch(str(exc)) from None
    if os.path.isfile(npz):
        pol = NumpyPolicy.load_npz(npz, meta)
    else:
        from stable_baselines3 import PPO

        try:
            model = PPO.load(path, device="cpu")
        except Exception as exc:   # a zip that SB3 cannot read: truncated or corrupt file, other algorithm
            raise UserError(f"model file {path}: not a loadable PPO model ({type(exc).__name__}: "
                            f"{_first_line(exc)})") from None
        pol = NumpyPolicy.from_sb3(model, meta)
        if not meta:
            pol.meta = {"obs_shape": [int(x) for x in model.observation_space.shape],
                        "action_shape": [int(x) for x in model.action_space.shape]}
    pol.meta.setdefault("path", path)
    return pol


# ------------------------------------------------------------------------------------ checks
def chain_dict(chain: Chain) -> dict:
    """The chain as JSON, as stored in a model's metadata.

    Parameters
    ----------
    chain : gsj_core.Chain

    Returns
    -------
    dict
        ``n``, ``lengths``, ``twists``, ``beta_lo``, ``beta_hi``, ``gamma_lo``, ``gamma_hi``,
        ``link_radius``.
    """
    return {"n": int(chain.n), "lengths": [float(x) for x in chain.lengths],
            "twists": [float(x) for x in chain.twists], "beta_lo": [float(x) for x in chain.beta_lo],
            "beta_hi": [float(x) for x in chain.beta_hi], "gamma_lo": [float(x) for x in chain.gamma_lo],
            "gamma_hi": [float(x) for x in chain.gamma_hi], "link_radius": float(chain.link_radius)}


def observation_probe(chain: Chain | None = None, version=gsj_env.OBS_VERSION) -> list:
    """A fingerprint of the observation layout and computation (rays included).

    The first observation of the paper's world (the Section 4.1 pose in its cylinder,
    ``gsj_env.worlds.paper_world``), rounded to 1e-4: it does not depend on how procedural tunnels are
    generated. Stored in the model JSON and compared by :func:`check_model`, so that a model trained on
    another observation of the same size is refused rather than silently misused.

    Parameters
    ----------
    chain : gsj_core.Chain, optional
        Default the paper's arm.
    version : int or str
        The observation layout (``gsj_env.observation.LAYOUTS``; default ``gsj_env.OBS_VERSION``).

    Returns
    -------
    list of float

    Raises
    ------
    ValueError
        For a chain the paper's world is not defined for (n != 5), or an unknown version.

    Notes
    -----
    Computed once per process for each chain and version (:data:`_PROBES`): the probe is a property of
    this gsj_env's code, so every model loaded later, and every worker forked after it, reuses it instead
    of building the paper's world and a pybullet client again.
    """
    observer = Observer(version)                 # an unknown version fails here, before the memo
    key = (chain_key(chain if chain is not None else Chain.paper()), observer.version)
    probe = _PROBES.get(key)
    if probe is None:
        world = gsj_env.worlds.paper_world(chain)
        with Problem(world, chain) as prob:
            obs = observer(prob, prob.sections[0], prob.start())
        probe = _PROBES[key] = [round(float(x), 4) for x in obs]
    return list(probe)


#: :func:`observation_probe`'s results in this process, per (chain, observation version)
_PROBES: dict = {}


def model_obs_version(policy: NumpyPolicy) -> int:
    """The observation layout a model was trained on: its JSON's ``obs_version``.

    A zip without metadata (e.g. trained by rl-baselines3-zoo on the registered env) was trained on the
    env's default layout, ``gsj_env.OBS_VERSION``.

    Parameters
    ----------
    policy : NumpyPolicy

    Returns
    -------
    int
        A key of ``gsj_env.observation.LAYOUTS``.

    Raises
    ------
    ModelMismatch
        For a version this gsj_env does not build.
    """
    ver = policy.meta.get("obs_version", gsj_env.OBS_VERSION)
    try:
        v = int(ver)
    except (TypeError, ValueError):
        v = None
    if v not in LAYOUTS:
        raise ModelMismatch(f"{policy.meta.get('path', 'the model')} was trained with observation version {ver!r}, "
                            f"this gsj_env builds {sorted(LAYOUTS)}: retrain it (docs/training.md)")
    return v


def multi_arm(policy: NumpyPolicy) -> bool:
    """Whether a model was trained on a distribution of arms (``arms`` in its JSON's ``env_kwargs``, an
    observation of the same size for every n): it is then not tied to the chain its JSON names.

    Parameters
    ----------
    policy : NumpyPolicy

    Returns
    -------
    bool
    """
    return "arms" in (policy.meta.get("env_kwargs") or {})


def check_model(policy: NumpyPolicy, problem: Problem) -> None:
    """Refuse a model that was not trained for this problem's chain and observation.

    Compares the metadata's chain (not for a :func:`multi_arm` model), ``obs_version`` (a layout of
    ``gsj_env.observation.LAYOUTS``, :func:`model_obs_version`) and ``obs_probe`` (against
    :func:`observation_probe` in that layout, within :data:`agents.model_checks.PROBE_TOL`, for the problem's chain, or the
    paper's arm for a multi-arm model; once per loaded model), and the action size (3 per section).

    Parameters
    ----------
    policy : NumpyPolicy
    problem : gsj_env.Problem

    Raises
    ------
    ModelMismatch
        Naming what differs.
    """
    meta = policy.meta
    where = meta.get("path", "the model")
    chain = problem.chain
    multi = multi_arm(policy)
    if not multi:
        check_model_chain(meta, chain, "this problem")
    version = model_obs_version(policy)
    check_model_probe(policy, lambda: observation_probe(Chain.paper() if multi else chain, version),
                      "the paper's world")
    if policy.act_dim != 3:
        raise ModelMismatch(f"{where} has {policy.act_dim} actions per section, the placement takes 3")


# ------------------------------------------------------------------------------------- observation
class ModelSet:
    """The model(s) a learned planner may use: one given file, or the shipped ones
    (:func:`shipped_model_paths`), of which each problem gets the first that fits it.

    Parameters
    ----------
    model : str or os.PathLike, optional
        One model file; default the shipped models.

    Attributes
    ----------
    entries : list of tuple
        (path, NumpyPolicy, Observer in the model's layout), in the order tried.
    """

    def __init__(self, model=None):
        paths = [os.fspath(model)] if model is not None else shipped_model_paths()
        self.entries = []
        for path in paths:
            pol = load_policy(path)
            self.entries.append((path, pol, Observer(model_obs_version(pol))))

    def pick(self, problem: Problem) -> tuple:
        """The first model that fits ``problem`` (:func:`check_model` and the observation size).

        Parameters
        ----------
        problem : gsj_env.Problem

        Returns
        -------
        tuple
            (path, NumpyPolicy, Observer).

        Raises
        ------
        ModelMismatch
            The first model's reason when none fits.
        """
        first = None
        for path, pol, obs in self.entries:
            try:
                check_model(pol, problem)
                got = obs.spec(problem).size
                if got != pol.obs_dim:
                    raise ModelMismatch(f"{path}: trained on observations of size {pol.obs_dim}, the environment "
                                        f"builds {got}: retrain it (docs/training.md)")
            except ModelMismatch as exc:
                first = first or exc
                continue
            return path, pol, obs
        raise first
