"""Scene parameters: frozen dataclasses for the scene TOML schema.

A :class:`Scene` holds everything the closed-form laws and the simulator need, in SI
units. Every key has a default from the thesis's table II.2, so an empty TOML file is the
thesis beam. Values are validated when a scene is built, with one message naming the key.
The module is over the package's 500-line guide on purpose: it is the schema, one
dataclass per TOML section with its own checks, read top to bottom as the file format.

Examples
--------
>>> scene = Scene()
>>> round(scene.plate.D, 4)          # flexural rigidity, J
5.5476
>>> s2 = scene.with_overrides(["adhesion.Ea=0.08"])
>>> s2.adhesion.Ea
0.08
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path

import tomli_w

from bondlab._toml import read_toml
from bondlab.errors import InputError

__all__ = [
    "Adhesion",
    "Blade",
    "Cavity",
    "Edges",
    "Fluid",
    "Gravity",
    "Initial",
    "Plate",
    "Run",
    "Scene",
    "Substrate",
    "load_scene",
    "model_dir",
    "scene_key",
    "scene_path",
]

SCENARIOS = ("wave", "blade")
PROFILES = ("parabolic", "cubic")
PLATE_STARTS = ("straight", "conformed")
SUPPORTS = ("clamped", "spacer", "free", "chuck")
SUBSTRATES = ("flat", "bow", "sinusoid", "spacer")
MECH_EDGES = ("pivot", "clamped", "free", "symmetry", "blade")
FLUID_EDGES = ("reservoir", "watertight", "symmetry")


#: Largest adhesion energy accepted, J m⁻². An adhesion energy cannot exceed the fracture
#: energy of the bonded solid: a fully covalent (annealed) Si–Si interface reaches about
#: 2.5 J m⁻², room-temperature bonding tens of mJ m⁻² (docs/physics.md §2: ~40 → 80
#: mJ m⁻²). A value above 10 J m⁻² is a unit slip (mJ for J), not an energy.
EA_MAX_J_M2 = 10.0


def _positive(where, name, value, strict=True):
    ok = value > 0 if strict else value >= 0
    if not ok or math.isnan(value):
        raise InputError(where, name, "> 0" if strict else ">= 0", value)


def _finite_non_negative(where, name, value):
    if not (math.isfinite(value) and value >= 0):
        raise InputError(where, name, "a finite number >= 0", value)


def _finite_positive(where, name, value):
    if not (math.isfinite(value) and value > 0):
        raise InputError(where, name, "a finite number > 0", value)


def _choice(where, name, value, choices):
    if value not in choices:
        raise InputError(where, name, "one of " + ", ".join(repr(c) for c in choices), value)


@dataclass(frozen=True)
class Plate:
    """The moving wafer (or beam): a thin Kirchhoff plate (eq. II.7).

    Parameters
    ----------
    E : float
        Young's modulus, Pa.
    nu : float
        Poisson's ratio, in (-1, 0.5).
    rho : float
        Density, kg m⁻³.
    thickness : float
        Wafer thickness tw, m.
    length : float
        Beam length 2R along the propagation, m.
    width : float
        Beam width w, m; ``inf`` for the infinitely wide (1D) plate.
    """

    E: float = 160e9
    nu: float = 0.29
    rho: float = 2330.0
    thickness: float = 725e-6
    length: float = 0.2
    width: float = 0.02

    def validate(self, where: str) -> None:
        _finite_positive(where, "plate.E", self.E)
        if not -1.0 < self.nu < 0.5:
            raise InputError(where, "plate.nu", "a Poisson ratio in (-1, 0.5)", self.nu)
        _finite_positive(where, "plate.rho", self.rho)
        _finite_positive(where, "plate.thickness", self.thickness)
        _finite_positive(where, "plate.length", self.length)
        if not self.width > 0:  # inf: the infinitely wide (1D) plate; NaN fails too
            raise InputError(where, "plate.width", "a number > 0 (inf: infinitely wide)",
                             self.width)
        if self.thickness >= self.length:
            raise InputError(where, "plate.thickness", "smaller than plate.length", self.thickness)

    @property
    def Ee(self) -> float:
        """Plate (biaxial) modulus E/(1 − ν²), Pa."""
        return self.E / (1.0 - self.nu**2)

    @property
    def D(self) -> float:
        """Flexural rigidity D = Ee tw³ / 12, J (eq. II.7)."""
        return self.Ee * self.thickness**3 / 12.0

    @property
    def R(self) -> float:
        """Half length R, m."""
        return 0.5 * self.length

    @property
    def is_1d(self) -> bool:
        """True for an infinitely wide plate (width = inf)."""
        return math.isinf(self.width)


@dataclass(frozen=True)
class Fluid:
    """The air film (Reynolds lubrication, eq. II.7). ``eta``: dynamic viscosity, Pa s."""

    eta: float = 1.85e-5

    def validate(self, where: str) -> None:
        _finite_positive(where, "fluid.eta", self.eta)


@dataclass(frozen=True)
class Adhesion:
    """The Gaussian adhesion well (eqs. II.5, II.6).

    Parameters
    ----------
    Ea : float
        Adhesion energy, J m⁻².
    z0 : float
        Cut-off (equilibrium gap of the bonded state), m.
    beta : float
        Well width, m (a regularisation: results must not depend on it for β ≤ 50 nm).
    """

    Ea: float = 0.04
    z0: float = 50e-9
    beta: float = 10e-9

    def validate(self, where: str) -> None:
        if not (math.isfinite(self.Ea) and 0 < self.Ea <= EA_MAX_J_M2):
            raise InputError(where, "adhesion.Ea",
                             f"an adhesion energy in (0, {EA_MAX_J_M2:g}] J/m²", self.Ea)
        _finite_positive(where, "adhesion.z0", self.z0)
        _finite_positive(where, "adhesion.beta", self.beta)


@dataclass(frozen=True)
class Blade:
    """The blade: initial opening for a ``wave``, stopping blade for a ``blade`` scene (m)."""

    thickness: float = 150e-6

    def validate(self, where: str) -> None:
        _finite_positive(where, "blade.thickness", self.thickness)


@dataclass(frozen=True)
class Initial:
    """Initial shape of the plate.

    Parameters
    ----------
    profile : str
        ``parabolic`` (the retracting blade's opening, eq. II.8) or ``cubic`` (the blade
        equilibrium, eq. II.9).
    plate : str
        On a shaped substrate, what the ``parabolic`` opening is added to: ``straight``,
        the stress-free straight plate through the start edge that clears the substrate,
        or ``conformed``, the plate that follows the substrate (docs/physics.md §3). The
        two are the same plate on a flat substrate.
    """

    profile: str = "parabolic"
    plate: str = "straight"

    def validate(self, where: str) -> None:
        _choice(where, "initial.profile", self.profile, PROFILES)
        _choice(where, "initial.plate", self.plate, PLATE_STARTS)


@dataclass(frozen=True)
class Substrate:
    """Shape of the bottom wafer, subtracted from the gap in every equation (II.3).

    Parameters
    ----------
    shape : str
        ``flat``, ``bow`` (eq. II.17), ``sinusoid`` (eq. II.18) or ``spacer`` (eq. IV.14).
    bow : float
        Bow height b, m (``bow`` and ``spacer``).
    amplitude : float
        Sinusoid amplitude a, m.
    periods : int
        Sinusoid n (number of half periods per half length).
    spacer_length : float
        Rb, distance from the start edge to the spacer, m (``spacer``).
    deformable : bool
        The bottom wafer bends (the two-plate model, 1D and 2D time runs): the gap is
        u_top − u_bottom and the bottom wafer feels −p, −Matt and its own weight. Its
        natural shape is ``shape``.
    thickness, E : float
        The deformable bottom wafer's thickness (m) and Young's modulus (Pa); its ν and
        density are the plate's.
    support : str
        The deformable bottom wafer's support: ``clamped`` at both ends; ``spacer``,
        clamped at both ends and held at ``spacer_height`` at ``spacer_x`` (Fig. IV.31);
        ``free``, held with the top wafer at the start edge and free elsewhere (two
        identical free wafers: the symmetric pair); ``chuck``, lying on a flat rigid
        chuck at altitude 0 under its own weight, free to lift off it (1D and 2D time runs).
    spacer_height, spacer_x : float
        H and the spacer's position for ``support = "spacer"``, m.
    """

    shape: str = "flat"
    bow: float = 0.0
    amplitude: float = 0.0
    periods: int = 2
    spacer_length: float = 0.09
    deformable: bool = False
    thickness: float = 725e-6
    E: float = 160e9
    support: str = "clamped"
    spacer_height: float = 0.0
    spacer_x: float = 0.085

    def validate(self, where: str) -> None:
        _choice(where, "substrate.shape", self.shape, SUBSTRATES)
        _finite_non_negative(where, "substrate.bow", self.bow)
        _finite_non_negative(where, "substrate.amplitude", self.amplitude)
        if self.periods < 1:
            raise InputError(where, "substrate.periods", "an integer >= 1", self.periods)
        _finite_positive(where, "substrate.spacer_length", self.spacer_length)
        if not isinstance(self.deformable, bool):
            raise InputError(where, "substrate.deformable", "true or false", self.deformable)
        _finite_positive(where, "substrate.thickness", self.thickness)
        _finite_positive(where, "substrate.E", self.E)
        _choice(where, "substrate.support", self.support, SUPPORTS)
        _finite_non_negative(where, "substrate.spacer_height", self.spacer_height)
        _finite_positive(where, "substrate.spacer_x", self.spacer_x)


@dataclass(frozen=True)
class Edges:
    """Boundary conditions of table II.1.

    Mechanical: ``pivot`` (u = z0, u_nn = 0), ``clamped`` (u = z0, u_n = 0), ``free``,
    ``symmetry``, ``blade`` (far edge pivots at z0 + tb). Fluid: ``reservoir`` (v = 0),
    ``watertight`` (∂v/∂n = 0), ``symmetry``.
    """

    start: str = "pivot"
    far: str = "free"
    sides: str = "free"
    start_fluid: str = "reservoir"
    far_fluid: str = "reservoir"
    sides_fluid: str = "reservoir"

    def validate(self, where: str) -> None:
        _choice(where, "edges.start", self.start, ("pivot", "clamped"))
        _choice(where, "edges.far", self.far, ("free", "blade", "pivot", "clamped"))
        _choice(where, "edges.sides", self.sides, ("free", "symmetry"))
        for name in ("start_fluid", "far_fluid", "sides_fluid"):
            _choice(where, f"edges.{name}", getattr(self, name), FLUID_EDGES)


@dataclass(frozen=True)
class Cavity:
    """A cavity etched in the bottom wafer: no adhesion inside, gap + depth for the air.

    Coordinates are in the beam frame: x from the start edge (0 … length), y from the
    beam's lower long edge (0 … width); ``-inf``/``inf`` mean "to the edge".
    ``kind = "mask"`` takes the rectangles and polygons of ``model/masks/<file>``,
    shifted by ``x0``/``y0``.
    """

    kind: str = "rect"
    x0: float = 0.0
    x1: float = 0.0
    y0: float = -math.inf
    y1: float = math.inf
    depth: float = 10e-6
    file: str = ""

    def validate(self, where: str, plate: Plate, index: int) -> None:
        key = f"cavity[{index}]"
        _choice(where, f"{key}.kind", self.kind, ("rect", "mask"))
        _finite_positive(where, f"{key}.depth", self.depth)
        if self.kind == "mask":
            if not self.file:
                raise InputError(where, f"{key}.file", "a mask file name under model/masks")
            return
        if not (0.0 <= self.x0 < self.x1 <= plate.length):
            raise InputError(
                where, f"{key}.x0/x1", f"0 <= x0 < x1 <= plate.length = {plate.length}",
                (self.x0, self.x1),
            )
        if not self.y0 < self.y1:
            raise InputError(where, f"{key}.y0/y1", "y0 < y1", (self.y0, self.y1))
        if self.y1 <= 0.0 or self.y0 >= plate.width:
            raise InputError(
                where, f"{key}.y0/y1", f"an interval overlapping the beam 0..{plate.width}",
                (self.y0, self.y1),
            )


@dataclass(frozen=True)
class Gravity:
    """Gravity acceleration g, m s⁻² (0 switches gravity off)."""

    g: float = 9.81

    def validate(self, where: str) -> None:
        if not math.isfinite(self.g):
            raise InputError(where, "gravity.g", "a finite number", self.g)


@dataclass(frozen=True)
class Run:
    """What to simulate: physical duration ``t_end`` (s) of a ``wave`` scene."""

    t_end: float = 5.0

    def validate(self, where: str) -> None:
        _finite_positive(where, "run.t_end", self.t_end)


_SECTIONS = {
    "plate": Plate,
    "fluid": Fluid,
    "adhesion": Adhesion,
    "blade": Blade,
    "initial": Initial,
    "substrate": Substrate,
    "edges": Edges,
    "gravity": Gravity,
    "run": Run,
}


@dataclass(frozen=True)
class Scene:
    """A whole bonding scene (the scene TOML of docs/design.md), validated on construction.

    Parameters
    ----------
    scenario : str
        ``"wave"`` (front propagation) or ``"blade"`` (static equilibrium on a blade).
    name : str
        Free label (defaults to the file stem when loaded).
    source : str
        Where the scene came from, used in error messages.
    """

    scenario: str = "wave"
    name: str = "scene"
    plate: Plate = field(default_factory=Plate)
    fluid: Fluid = field(default_factory=Fluid)
    adhesion: Adhesion = field(default_factory=Adhesion)
    blade: Blade = field(default_factory=Blade)
    initial: Initial = field(default_factory=Initial)
    substrate: Substrate = field(default_factory=Substrate)
    edges: Edges = field(default_factory=Edges)
    gravity: Gravity = field(default_factory=Gravity)
    run: Run = field(default_factory=Run)
    cavities: tuple[Cavity, ...] = ()
    source: str = field(default="<scene>", compare=False)

    def __post_init__(self):
        where = self.source
        _choice(where, "scenario", self.scenario, SCENARIOS)
        for name in _SECTIONS:
            getattr(self, name).validate(where)
        for i, cav in enumerate(self.cavities):
            cav.validate(where, self.plate, i)
        if self.blade.thickness >= self.plate.length:
            raise InputError(where, "blade.thickness", "smaller than plate.length",
                             self.blade.thickness)

    # -- derived quantities ---------------------------------------------------------
    @property
    def G(self) -> float:
        """Gravity load per unit area G = −ρ g tw, Pa (eq. II.4)."""
        return -self.plate.rho * self.gravity.g * self.plate.thickness

    # -- (de)serialisation ---------------------------------------------------------
    def to_dict(self) -> dict:
        """Plain nested dict in the TOML layout (cavities as ``cavity`` list)."""
        out: dict = {"scenario": self.scenario, "name": self.name}
        for name in _SECTIONS:
            out[name] = dataclasses.asdict(getattr(self, name))
        if self.cavities:
            out["cavity"] = [dataclasses.asdict(c) for c in self.cavities]
        return out

    def to_toml(self) -> str:
        """The scene as TOML text (round-trips through :func:`Scene.from_dict`)."""
        return tomli_w.dumps(self.to_dict())

    def digest(self) -> str:
        """A short content hash of the physics (used to cache model results)."""
        d = self.to_dict()
        d.pop("name", None)
        return hashlib.sha256(tomli_w.dumps(d).encode()).hexdigest()[:16]

    @classmethod
    def from_dict(cls, data: dict, source: str = "<scene>", name: str | None = None) -> Scene:
        """Build a scene from a nested dict; unknown keys and wrong types are refused."""
        data = dict(data)
        kwargs: dict = {"source": source}
        for key in ("scenario", "name"):
            if key in data:
                value = data.pop(key)
                if not isinstance(value, str):
                    raise InputError(source, key, "a string", value)
                kwargs[key] = value
        if name is not None and "name" not in kwargs:
            kwargs["name"] = name
        for section, klass in _SECTIONS.items():
            if section in data:
                kwargs[section] = _build(klass, data.pop(section), source, section)
        if "cavity" in data:
            raw = data.pop("cavity")
            if not isinstance(raw, list):
                raise InputError(source, "cavity", "an array of tables [[cavity]]", raw)
            kwargs["cavities"] = tuple(
                _build(Cavity, c, source, f"cavity[{i}]") for i, c in enumerate(raw)
            )
        if data:
            bad = sorted(data)[0]
            allowed = ["scenario", "name", *_SECTIONS, "cavity"]
            raise InputError(source, bad, "a known section: " + ", ".join(allowed))
        return cls(**kwargs)

    def with_overrides(self, assignments: typing.Iterable[str], origin: str = "--set"
                       ) -> Scene:
        """Return a copy with ``section.key=value`` assignments applied (the ``--set`` option).

        Values are parsed as TOML values (``1e-3``, ``inf``, ``"cubic"``); a bare word that is
        not a TOML value is taken as a string. An assignment that makes the scene invalid
        is named as the error's source: ``<origin> adhesion.Ea=nan: adhesion.Ea: ...``.
        """
        data = self.to_dict()
        applied: list[tuple[str, str]] = []  # (key, the assignment as typed)
        for text in assignments:
            if "=" not in text:
                raise InputError(origin, text, "section.key=value")
            key, raw = (s.strip() for s in text.split("=", 1))
            value = _parse_value(raw)
            parts = key.split(".")
            if len(parts) == 1 and parts[0] in ("scenario", "name"):
                data[parts[0]] = value
                applied.append((key, text.strip()))
                continue
            if len(parts) != 2 or parts[0] not in _SECTIONS:
                raise InputError(f"{origin} {text.strip()}", key, "section.key with section "
                                 "one of " + ", ".join(_SECTIONS))
            section, name = parts
            data.setdefault(section, {})[name] = value
            applied.append((key, text.strip()))
        try:
            return Scene.from_dict(data, source=self.source)
        except InputError as exc:
            raise _blame_override(exc, applied, origin) from None


def _blame_override(exc: InputError, applied: list[tuple[str, str]], origin: str
                    ) -> InputError:
    """Name the ``--set`` assignment that made a valid scene invalid as the error's source.

    The assignment whose key is the refused field is blamed; else those whose key the
    message names (``plate.thickness: expected smaller than plate.length``); else all.
    """
    if not applied:
        return exc
    blamed = [text for key, text in applied if key == exc.field]
    if not blamed:
        message = f"{exc.field} {exc.expected}"
        blamed = [text for key, text in applied if key in message]
    blamed = blamed or [text for _, text in applied]
    source = " ".join(f"{origin} {text}" for text in dict.fromkeys(blamed))
    return InputError(source, exc.field, exc.expected, exc.got)


def scene_key(key: str, source: str, field: str = "key") -> tuple[str, str]:
    """Check that ``section.key`` names a numeric scene key; return (section, name).

    Parameters
    ----------
    key : str
        ``section.key`` (``adhesion.Ea``).
    source, field : str
        Where the key came from, for the error message.

    Raises
    ------
    InputError
        Not ``section.key``, an unknown section or key, or a key that is not a number.

    Examples
    --------
    >>> scene_key("adhesion.Ea", "compare.toml")
    ('adhesion', 'Ea')
    """
    parts = key.split(".") if isinstance(key, str) else []
    if len(parts) != 2 or parts[0] not in _SECTIONS:
        raise InputError(source, field, "section.key with section one of "
                         + ", ".join(_SECTIONS), key)
    section, name = parts
    hints = typing.get_type_hints(_SECTIONS[section])
    if name not in hints:
        raise InputError(source, field, f"a key of [{section}]: "
                         + ", ".join(sorted(hints)), key)
    if hints[name] is not float:
        raise InputError(source, field, "a numeric scene key", key)
    return section, name


def _parse_value(raw: str):
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def _build(klass, raw, source: str, section: str):
    """Build one section dataclass from a TOML table, checking names and types."""
    if not isinstance(raw, dict):
        raise InputError(source, section, "a table", raw)
    hints = typing.get_type_hints(klass)
    known = {f.name for f in dataclasses.fields(klass)}
    kwargs = {}
    for key, value in raw.items():
        if key not in known:
            raise InputError(source, f"{section}.{key}",
                             "one of " + ", ".join(sorted(known)) + " (unknown key)")
        want = hints[key]
        if want is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(source, f"{section}.{key}", "a number", value)
            value = float(value)
        elif want is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise InputError(source, f"{section}.{key}", "an integer", value)
        elif want is str and not isinstance(value, str):
            raise InputError(source, f"{section}.{key}", "a string", value)
        kwargs[key] = value
    return klass(**kwargs)


def load_scene(path: str | Path, overrides: typing.Iterable[str] = (),
               origin: str = "--set") -> Scene:
    """Read a scene TOML file (opened read-only) and apply ``--set`` overrides.

    Parameters
    ----------
    path : str or Path
        A TOML file, or the name of a bundled scene (``thesis_beam``) under ``model/scenes``.
    overrides : iterable of str
        ``section.key=value`` assignments.
    origin : str
        Where the overrides came from, for error messages (``--set``, or a file's key).

    Returns
    -------
    Scene
    """
    p = scene_path(path)
    data = read_toml(p, "an existing scene TOML file")
    scene = Scene.from_dict(data, source=str(p), name=p.stem)
    return scene.with_overrides(overrides, origin) if overrides else scene


def model_dir() -> Path:
    """The embedded scene library (``model/``): in the wheel, or beside the source tree."""
    here = Path(__file__).resolve().parent
    for cand in (here / "_model", here.parent / "model"):
        if (cand / "scenes").is_dir():
            return cand
    raise InputError(str(here), "model", "the bundled model/ folder (reinstall bondlab)")


def scene_path(path: str | Path) -> Path:
    """Resolve a scene argument: an existing file, or a bundled scene name."""
    p = Path(path)
    if p.exists():
        return p
    bundled = model_dir() / "scenes" / (p.stem + ".toml")
    if p.parent == Path(".") and bundled.exists():
        return bundled
    return p
