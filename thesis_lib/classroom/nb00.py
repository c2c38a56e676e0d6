"""Notebook 00 (start here): the map of the package — notebooks, glossary, symbols, equations.

Data only, plus two generated things: :func:`equation_index` (equation number → library
functions, read from the library's docstrings, completed by :data:`EQUATION_SUPPLEMENT` for
equations whose functions do not cite their number) and :func:`lookup` (the widget's callback).
Every dotted name here is resolved by ``tests/test_widgets_00.py``, so a renamed function fails
a test instead of leaving a dead entry.
"""
from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from dataclasses import dataclass

from thesis_lib.classroom import core

__all__ = ["Notebook", "NOTEBOOKS", "LAB_TIME", "header_lab_minutes", "GLOSSARY", "SYMBOLS",
           "EQUATION_SUPPLEMENT", "resolve", "equation_index", "equation_notebooks", "lookup",
           "make_widget", "check_eqm", "check_eq26_function",
           "check_learning_rate_name"]


@dataclass(frozen=True)
class Notebook:
    """One notebook of the course."""

    number: str
    file: str
    title: str
    teaches: str
    lab_minutes_fallback: int | None
    """Lab time of a notebook not written yet (``None`` once it exists: its header says it)."""
    sections: str
    """Thesis sections it covers."""
    needs: str = "Python only"
    """What it needs beyond the ``.venv`` (data ship in ``data/external/``)."""
    status: str = "ready"
    uses: str = ""
    """Equations it uses but another notebook teaches (``"Eq 2.7, 4.1"``), for the index."""

    @property
    def lab_minutes(self) -> int | None:
        """Class time a lab needs (reading, widgets, exercises), as the notebook's own header
        states it ("Lab time about 45 min"): one source; the fallback only while it is absent."""
        from thesis_lib.paths import ROOT

        path = ROOT / "notebooks" / self.file
        found = header_lab_minutes(path) if path.is_file() else None
        return found if found is not None else self.lab_minutes_fallback


LAB_TIME = re.compile(r"lab\s+time\W*\s*(?:about|≈|~)?\s*(\d+)\s*min", re.I)
"""How a notebook's header states its lab time: "Lab time about 45 min", "**Lab time:** about 40
minutes"."""


def header_lab_minutes(path) -> int | None:
    """The lab time (minutes) stated in the header of the notebook at ``path`` (its first three
    markdown cells), or ``None`` if it states none."""
    import json
    from pathlib import Path

    cells = json.loads(Path(path).read_text(encoding="utf-8")).get("cells", [])
    header = [c for c in cells if c.get("cell_type") == "markdown"][:3]
    for c in header:
        src = c.get("source", "")
        m = LAB_TIME.search("".join(src) if isinstance(src, list) else str(src))
        if m:
            return int(m.group(1))
    return None


NOTEBOOKS: tuple[Notebook, ...] = (
    Notebook("00", "00_start_here.ipynb", "Start here",
             "what the package is, the order of the notebooks, glossary, symbols, equations", None,
             "—"),
    Notebook("01", "01_rotations_euler.ipynb", "Rotations and Euler ZYX",
             "frames as homogeneous transforms; roll, pitch, yaw; the ZYX round trip and gimbal lock",
             None, "§2.2–2.3, Eq 2.1–2.7"),
    Notebook("02", "02_forward_kinematics.ipynb", "Forward kinematics of the arm",
             "the DH model of the RRR arm on a moving base, and where its end-effector points",
             None, "§2.4, §2.5.3, §4.1, Eq 2.8–2.10, 2.21, 4.1",
             uses="Eq 2.7, 2.13, 2.19"),
    Notebook("03", "03_inverse_kinematics.ipynb", "Inverse kinematics of the pointing",
             "solving for the joints: the thesis's gradient method (η, ζ), damped least squares, "
             "the closed form; Case I/II, Table 6", None, "§2.5, §5.1, §5.4, Eq 2.11–2.22"),
    Notebook("04", "04_tilt_heading.ipynb", "Tilt and heading from the IMU",
             "roll and pitch from gravity, tilt-compensated yaw from the magnetometer", None,
             "§3.2, §5.2, Eq 3.1–3.11, 5.1, Table 5",
             needs="the shipped recordings (BROAD, sunsided)"),
    Notebook("05", "05_sensor_noise_shapiro.ipynb", "Sensor noise and Shapiro–Wilk",
             "conditioning raw counts; is the angle noise Gaussian? (W and p vs sample size)", None,
             "§3.3.1, §5.2, Eq 3.12–3.13, 5.1", needs="the shipped MPU6050/HMC5883L recordings",
             uses="Eq 3.6–3.7, 3.11"),
    Notebook("06", "06_kalman_tuning.ipynb", "The Kalman filter and its tuning",
             "the 2-state angle/bias filter of the sketch; choosing Q and R against motion capture",
             None, "§3.3, §5.3, Eq 3.14–3.31", needs="the shipped BROAD trials",
             uses="Eq 3.12"),
    Notebook("07", "07_prototype.ipynb", "The prototype from a notebook",
             "the whole loop — IMU, Kalman, serial link, IK, servos — on the emulated Arduino",
             None, "§4.3, §5.4", needs="the emulated prototype: `make firmware` (Debian gcc-avr, avr-libc, binutils-avr, arduino-core-avr, simavr, libsimavr-dev; `make sysdeps`)",
             uses="Eq 2.6–2.7, 3.6–3.7, 3.11, 4.1"),
    Notebook("08", "08_onboard.ipynb", "Onboard vs host pointing",
             "why the thesis's loop was slow, and the IK moved onto the Arduino: true pointing "
             "error, latency and cycle budget of both architectures", None, "§4.3, §5.4, §6",
             needs="as 07; its live prototype cell also `make web` (Debian nodejs, npm)",
             uses="Eq 2.10"),
    Notebook("09", "09_sea.ipynb", "A ship at sea, a satellite",
             "the pointing arm on a rolling ship tracking a satellite, end to end: look angles, "
             "a JONSWAP sea, none / host-in-the-loop / onboard", None, "§1, §4.3, §6", needs="as 07",
             uses="Eq 2.7, 4.1"),
    Notebook("10", "10_estimators.ipynb", "Orientation estimators: quaternions and filters",
             "the unit quaternion; the complementary filter, Mahony, Madgwick and VQF's ideas as "
             "short functions; translation breaks the naive ones; why the thesis's three Kalman "
             "filters fail on real motion (BROAD); every estimator compared", None,
             "§3.3, §5.3, Eq 3.6–3.11, 3.24–3.31",
             needs="the shipped BROAD trials; g++ (Debian) for the onboard filter's host build, made on first use"),
    Notebook("11", "11_build_your_own.ipynb", "Build your own: the prototype on your desk",
             "parts, wiring (Figure 15's pins), flashing through the bootloader, finding the "
             "board, the self-test, calibrating level and magnetometer, Table 6 on the board",
             None, "§4.2, §5.4, Figures 15–20",
             needs="the emulated UNO with optiboot (as 07, plus Debian avrdude: `make sysdeps`); "
                   "a real board: THESIS_PORT",
             uses="Eq 5.1"),
)
"""The course, in order."""

GLOSSARY: dict[str, str] = {
    "EQM (erro quadrático médio)": "mean squared error, ½eᵀe in Eq 2.14 (Appendix B: mean(e.^2))",
    "erro": "error (e = x_d − x_e, Eq 2.22)",
    "tempo": "time (the sketch's `tempo` is the loop's start time, ms)",
    "tempo real": "real time",
    "tempo de convergência": "convergence time",
    "taxa de aprendizado": "learning rate (η, Appendix B `n`)",
    "critério de parada": "stopping criterion (ζ, Appendix B `ksi`)",
    "bola de raio ksi": "ball of radius ζ (the stopping region)",
    "iteração": "iteration (θ update in Case I; base step k in Figs 24–26)",
    "junta": "joint",
    "elo": "link",
    "efetuador (end-effector)": "end-effector (the tool at the tip of the arm)",
    "apontamento": "pointing",
    "base": "base (the moving platform the arm stands on)",
    "cinemática direta": "forward kinematics",
    "cinemática inversa": "inverse kinematics",
    "ângulos de Euler": "Euler angles",
    "rolagem / arfagem / guinada": "roll / pitch / yaw (the thesis uses the English words)",
    "matriz de rotação": "rotation matrix",
    "transformação homogênea": "homogeneous transform",
    "jacobiano": "Jacobian",
    "pseudoinversa": "pseudo-inverse",
    "gradiente descendente": "gradient descent",
    "acelerômetro": "accelerometer",
    "giroscópio": "gyroscope",
    "magnetômetro / bússola": "magnetometer / compass",
    "condicionamento dos sinais": "signal conditioning (offset and gain, Eq 5.1)",
    "ganho": "gain",
    "ruído": "noise",
    "desvio padrão": "standard deviation",
    "amostra": "sample",
    "filtro de Kalman": "Kalman filter",
    "matriz de covariância": "covariance matrix",
    "viés (bias)": "bias (of the gyroscope)",
    "regime permanente": "steady state",
    "servomotor": "servo motor",
    "protótipo": "prototype",
    "acurácia": "accuracy",
    "inconsistência / erro de digitação": "inconsistency / typo (here: the Erratum boxes)",
    "trabalhos futuros": "future work (§6: what notebooks 08–10 build)",
    "latência / atraso": "latency / delay (08: from a base motion to the servos' answer)",
    "embarcado": "on board, embedded (08: the IK on the Arduino itself)",
    "navio / embarcação": "ship / vessel (09)",
    "antena parabólica": "dish antenna (09: its beam must stay on the satellite)",
    "satélite geoestacionário": "geostationary satellite (09: a fixed point in the sky)",
    "quatérnio (unitário)": "(unit) quaternion (10: an orientation without gimbal lock)",
    "filtro complementar": "complementary filter (10: gyro for the fast, accelerometer for the slow)",
    "aceleração linear": "linear acceleration (10: what makes the accelerometer's tilt wrong)",
    "perturbação magnética": "magnetic disturbance (10: a magnet near the magnetometer)",
    "deriva": "drift (10: the integrated gyro error)",
    "repouso": "rest (10: the sensor not moving; where the gyro bias is learnt)",
    "placa (de sensores)": "board (the GY-87 sensor board; 11: the UNO and GY-87 on your desk)",
    "calibração / calibragem": "calibration (11: level and magnetometer, kept in the UNO's EEPROM)",
    "offset": "offset (the thesis keeps the English word; 11: the magnetometer's hard iron)",
}
"""Portuguese words of the thesis and its code → English."""

SYMBOLS: tuple[tuple[str, str, str, str], ...] = (
    # (thesis symbol, meaning, name in Appendix B (MATLAB) / C (sketch), name in this package)
    ("γ", "roll of the base (about x)", "B: g, angx; C: AccXangle (acc), KFangleX (Kalman)",
     "roll (first of a base=(roll, pitch, yaw) tuple)"),
    ("β", "pitch of the base (about y)", "B: b, angy; C: AccYangle, KFangleY",
     "pitch"),
    ("α", "yaw of the base (about z)", "B: a, angz; C: AccZangle (tilt-compensated), KFangleZ",
     "yaw"),
    ("θ1, θ2, θ3", "joint angles", "B: th1 th2 th3, Theta; C: th1 th2 th3",
     "theta (rad), IKResult.theta"),
    ("L1, L2, L3", "link lengths (cm)", "B: L1 = 0.3567*10 …", "kinematics.Arm: fields L1, L2, L3"),
    ("A1, A2, A3", "DH link transforms (Eq 2.9, Table 1)", "B: RRR1 RRR2 RRR3",
     "kinematics.dh_transform, Arm.link_transforms"),
    ("R_zyx", "base rotation (Eq 2.6)", "B: Tf", "rotations.euler_zyx_to_matrix"),
    ("T_final", "base + arm (Eq 4.1)", "B: THRRR3", "kinematics.Arm.forward"),
    ("x_e = [α_e, β_e]", "pointing of the end-effector x axis (Eq 2.21)", "B: f_rot, P_rot",
     "kinematics.Arm.pointing"),
    ("x_d", "desired pointing (goal)", "B: G = [pi/6; -pi/6]", "ik.CASE_I_GOAL (target=)"),
    ("e", "pointing error (Eq 2.22)", "B: G - P_rot", "ik.pointing_error"),
    ("EQM", "mean squared error (Eq 2.14)", "B: EQM = mean((G-P_rot).^2)", "IKResult.mse"),
    ("∇EQM", "gradient of the error (Eq 2.15)", "B: GradEQM", "(inside ik.solve_thesis)"),
    ("J", "Jacobian of the pointing (Eq 2.13)", "B: Jf, J", "kinematics.Arm.pointing_jacobian"),
    ("JᵀJ", "the matrix inverted in Eq 2.19", "B: J2", "(inside ik.solve_thesis)"),
    ("J†", "pseudo-inverse (Eq 2.19)", "B: psJ", "(inside ik.solve_thesis; numpy.linalg.pinv)"),
    ("η", "learning rate (Eq 2.16, 2.18)", "B: n = 0.4", "ik.ETA, eta="),
    ("ζ", "stopping bound on EQM", "B: ksi = 5e-4", "ik.ZETA, zeta="),
    ("δ", "damping added when det(JᵀJ) = 0", "B: 0.00001*eye(3)", "ik.THESIS_DELTA"),
    ("σ1, σ2", "process noise of angle and bias (Eq 3.18)", "C: Q_angle = 0.003, Q_gyro = 0.03",
     "kalman.AngleKalman(q_angle=, q_gyro=)"),
    ("R", "measurement noise variance (Eq 3.28)", "C: R_angle = 0.23*0.23",
     "kalman.AngleKalman(r_angle=)"),
    ("P", "error covariance (Eq 3.26)", "C: XP_00 … XP_11", "kalman.AngleKalman: property P"),
    ("K", "Kalman gain (Eq 3.29)", "C: K_0, K_1", "kalman.AngleKalman: attribute K"),
    ("θ̇_b", "gyro bias state", "C: x_bias, y_bias, z_bias", "kalman.AngleKalman: attribute bias"),
    ("θ̇", "gyro rate (rad/s after conditioning)", "C: GyX = GX / 2500", "data.conditioning.condition_gyr"),
    ("Δt", "loop period", "C: DT = (millis() - tempo) / 1000", "kalman.dt_from_timestamps"),
    ("A_x, A_y, A_z", "conditioned accelerometer (g)", "C: AcX = (AX - 200) / 16400 …",
     "data.conditioning.condition_acc"),
    ("M_x, M_y, M_z", "conditioned magnetometer", "C: MgX = (MX + 390) / 354 …",
     "data.conditioning.condition_mag"),
    # notebook 10 (not thesis symbols; chosen not to clash with the thesis's γ β α η ζ σ)
    ("q = [w, x, y, z]", "10: unit quaternion, sensor → earth (ENU)", "—",
     "estimators.orientation.quat (multiply, rotate, angle)"),
    ("ω", "10: body rates (the gyro, rad/s), q ← q ⊗ exp(ωΔt/2)", "C: GyX, GyY, GyZ",
     "estimators.orientation.teaching.exp_step"),
    ("τ", "10: time constant of a correction or low-pass (s)", "—",
     "estimators.orientation.teaching.complementary(tau_acc=)"),
    ("k_P, k_I", "10: Mahony's proportional and integral gains", "—",
     "estimators.orientation.teaching.mahony(k_p=, k_i=)"),
    ("β_M", "10: Madgwick's gradient-step rate (rad/s; not the pitch β)", "—",
     "estimators.orientation.teaching.madgwick(beta=)"),
    # notebook 09 (not thesis symbols; the wave literature's γ, η, ζ, σ renamed to χ, ξ, μ, s)
    ("A_z, E_l", "09: the satellite's azimuth and elevation (look angles)", "—",
     "core.satellite.look_angles"),
    ("D_m", "09: magnetic declination (true → magnetic north, east positive)", "—",
     "core.satellite.declination (WMM2025)"),
    ("H_s, T_p", "09: significant wave height, peak period of the sea state", "—",
     "data.sea.SeaState, data.sea.jonswap(hs_m=, tp_s=)"),
    ("χ, s, ξ", "09: JONSWAP peak enhancement and width, surface elevation", "—",
     "data.sea.jonswap(gamma=) (χ), data.sea.SeaState"),
    ("μ", "09: damping ratio of the ship's roll and pitch", "—",
     "data.sea.second_order(damping=), data.sea.Vessel"),
    ("θ_3dB, d_dish, λ_w", "09: the dish's half-power beamwidth, diameter, wavelength", "—",
     "studies.sea_pointing.beamwidth_deg"),
)
"""Thesis symbol → meaning → Appendix B / C names → this package's names."""

EQUATION_SUPPLEMENT: dict[str, tuple[str, ...]] = {
    "2.8": ("kinematics.Arm.frames",),
    "2.10": ("kinematics.Arm.forward_base", "symbolic.fk_arm"),
    "2.11": ("kinematics.Arm.pointing",),
    "2.12": ("kinematics.Arm.pointing_jacobian",),
    "2.13": ("kinematics.Arm.pointing_jacobian", "symbolic.pointing_jacobian"),
    "2.14": ("ik.solve_thesis",),
    "2.15": ("ik.solve_thesis",),
    "2.16": ("ik.solve_thesis",),
    "2.17": ("ik.solve_thesis", "ik.solve_dls"),
    "2.18": ("ik.solve_thesis",),
    "2.19": ("ik.solve_thesis", "studies.guard_rounding.guard_rounding_study"),
    "2.20": ("ik.solve_thesis",),
    "2.21": ("kinematics.Arm.euler",),
    "3.2": ("data.synthetic.accel_from_tilt",),
    "3.3": ("rotations.euler_zyx_to_matrix",),
    "3.14": ("kalman.AngleKalman", "kalman.make_filterpy"),
    "3.15": ("kalman.AngleKalman", "kalman.make_filterpy"),
    "3.16": ("kalman.AngleKalman.step",),
    "3.17": ("kalman.AngleKalman.step",),
    "3.18": ("kalman.process_noise",),
    "3.19": ("kalman.AngleKalman.step",),
    "3.20": ("kalman.AngleKalman.step",),
    "3.21": ("kalman.AngleKalman.step",),
    "3.22": ("kalman.AngleKalman.step",),
    "3.23": ("kalman.AngleKalman.step",),
    "3.24": ("kalman.AngleKalman.step",),
    "3.25": ("kalman.AngleKalman.step",),
    "3.26": ("kalman.AngleKalman.step", "kalman.process_noise"),
    "3.27": ("kalman.AngleKalman.step",),
    "3.28": ("kalman.AngleKalman.step",),
    "3.29": ("kalman.AngleKalman.step",),
    "3.30": ("kalman.AngleKalman.step",),
    "3.31": ("kalman.AngleKalman.step", "kalman.run_batch"),
    "4.1": ("kinematics.Arm.forward",),
}
"""Equations whose functions do not cite the number in their docstrings (written by hand)."""

_EQ = re.compile(r"Eqs?\.?\s*\(?(\d)\.(\d+)(?:\s*[–-]\s*(?:\d\.)?(\d+))?")


def resolve(dotted: str):
    """The object named ``"module.attr[.attr]"`` under ``thesis_lib`` (``"ik.solve_thesis"``).

    Raises
    ------
    LookupError
        Naming the part that does not exist.
    """
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module("thesis_lib." + ".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for attr in parts[cut:]:
            if not hasattr(obj, attr):
                raise LookupError(f"thesis_lib.{dotted}: {attr!r} not found in "
                                  f"{getattr(obj, '__name__', obj)!r}")
            obj = getattr(obj, attr)
        return obj
    raise LookupError(f"thesis_lib.{dotted}: no such module")


def _cited(doc: str) -> set[str]:
    """Equation numbers cited in a docstring (``Eq 2.6``, ``Eq 3.6–3.7`` → 3.6, 3.7)."""
    out = set()
    for chap, first, last in _EQ.findall(doc):
        lo = int(first)
        hi = int(last) if last and int(last) >= lo and int(last) - lo <= 12 else lo
        out.update(f"{chap}.{k}" for k in range(lo, hi + 1))
    return out


def _members(mod) -> list[tuple[str, object]]:
    out = []
    for name, obj in vars(mod).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
            continue
        if inspect.isfunction(obj):
            out.append((name, obj))
        elif inspect.isclass(obj):
            out.append((name, obj))
            out += [(f"{name}.{m}", f) for m, f in vars(obj).items()
                    if not m.startswith("_") and (inspect.isfunction(f) or isinstance(f, property))]
    return out


def equation_index(include_figures: bool = False) -> dict[str, list[str]]:
    """Equation number → library functions, from the docstrings (+ :data:`EQUATION_SUPPLEMENT`).

    A function is listed under every equation its docstring cites (``Eq 2.6``, ``Eq 3.6–3.7``).
    Names are ``module.function`` relative to ``thesis_lib`` (``core.rotations.euler_zyx_to_matrix``).
    ``figures`` and ``classroom`` are left out unless ``include_figures``.
    """
    import thesis_lib

    index: dict[str, set[str]] = {}
    for info in pkgutil.walk_packages(thesis_lib.__path__, "thesis_lib."):
        short = info.name.removeprefix("thesis_lib.")
        if short.startswith("classroom") or short == "nbsetup" or (
                short.startswith("figures") and not include_figures) or \
                short.endswith("__main__"):          # a package's command line: runs on import
            continue
        mod = importlib.import_module(info.name)
        for name, obj in _members(mod):
            doc = inspect.getdoc(obj) or ""
            for eq in _cited(doc):
                index.setdefault(eq, set()).add(f"{short}.{name}")
    for eq, names in EQUATION_SUPPLEMENT.items():
        index.setdefault(eq, set()).update(names)
    key = lambda e: tuple(int(x) for x in e.split("."))
    return {eq: sorted(index[eq]) for eq in sorted(index, key=key)}


def _equation_numbers(text: str) -> list[str]:
    """Every equation number after the first "Eq" of ``text`` ("Eq 3.1–3.11, 5.1": ranges in
    full)."""
    text = text.split("Eq", 1)[1] if "Eq" in text else ""
    out = []
    for chap, first, last in re.findall(r"(\d)\.(\d+)(?:\s*[–-]\s*(?:\d\.)?(\d+))?", text):
        out += [f"{chap}.{k}" for k in range(int(first), int(last or first) + 1)]
    return out


def equation_notebooks(include_uses: bool = False) -> dict[str, list[str]]:
    """Equation number → the notebooks that teach it (from :data:`NOTEBOOKS`' ``sections``);
    with ``include_uses``, then those that use it (``uses``), as ``"08 (uses)"``."""
    out: dict[str, list[str]] = {}
    for nb in NOTEBOOKS:
        for eq in _equation_numbers(nb.sections):
            out.setdefault(eq, []).append(nb.number)
    if include_uses:
        for nb in NOTEBOOKS:
            for eq in _equation_numbers(nb.uses):
                if nb.number not in out.get(eq, []):
                    out.setdefault(eq, []).append(f"{nb.number} (uses)")
    return out


def lookup(term: str) -> core.Readout:
    """Widget callback: every glossary, symbol and equation entry matching ``term``."""
    t = term.strip().lower()
    out = core.Readout()
    if not t:
        return out
    for pt, en in GLOSSARY.items():
        if t in pt.lower() or t in en.lower():
            out[pt] = en
    for sym, meaning, thesis_code, ours in SYMBOLS:
        if t in " ".join((sym, meaning, thesis_code, ours)).lower():
            out[sym] = f"{meaning}; thesis code: {thesis_code}; here: {ours}"
    if re.fullmatch(r"(eq\s*)?\d\.\d+", t):
        eq = t.removeprefix("eq").strip()
        out[f"Eq {eq}"] = ", ".join(equation_index().get(eq, ["(no function)"]))
        taught = equation_notebooks(include_uses=True).get(eq)
        if taught:
            out[f"Eq {eq} taught in"] = ", ".join(f"notebook {n}" for n in taught)
    return out


def show_lookup(term: str = "ksi") -> core.Readout:
    """Widget view: print the matching entries (the Readout is displayed below the box)."""
    out = lookup(term)
    if not out:
        print(f"nothing matches {term!r}; try a Portuguese word, a symbol (η, γ) or 'eq 2.6'")
    return out


def make_widget():
    """A text box: type a Portuguese word, a symbol, a sketch name or ``eq 2.6``."""
    from ipywidgets import Text

    return core.build_interact(show_lookup, term=Text(value="ksi", description="look up",
                                                      continuous_update=False))


# ----------------------------------------------------------------------------- exercises
def _words(text: str) -> list[str]:
    import unicodedata

    plain = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode().lower()
    return re.findall(r"[a-z]+", plain)


@core.check("EQM are the initials of three Portuguese words; look each one up in the widget.",
            "E is for 'erro'; the glossary translates the Q word and the M word too.",
            "Eq 2.14 of the thesis defines the EQM: what is averaged there, and what is done "
            "to each error before averaging?")
def check_eqm(answer) -> core.CheckResult:
    """Exercise 1: what does EQM stand for, in English? Any equivalent form is right: the
    words in any inflection ("mean square(d) error"), the abbreviation MSE, or the Portuguese."""
    words = _words(answer)
    joined = "".join(words)
    english = {"mean": any(w in ("mean", "average", "averaged") for w in words),
               "squared": any(w.startswith("squar") for w in words),
               "error": any(w.startswith("error") for w in words)}
    portuguese = {"erro", "quadratico", "medio"} <= set(words)
    if joined == "rmse" or {"root", "raiz"} & set(words):
        return core.not_yet(repr(answer), "the EQM takes no root: that would be another "
                                          "quantity, in the errors' own units")
    if joined == "mse" or all(english.values()) or portuguese:
        return core.right(f"{answer!r}: EQM = erro quadrático médio = mean squared error "
                          "(Eq 2.14)")
    if joined == "eqm":
        return core.not_yet(repr(answer), "that is the abbreviation itself; write what it "
                                          "stands for")
    missing = [k for k, ok in english.items() if not ok]
    return core.not_yet(repr(answer), f"it has {3 - len(missing)} of the three words right; "
                        f"{len(missing)} {'is' if len(missing) == 1 else 'are'} missing or "
                        "another word")


@core.check("Find 'Eq 2.6' in the index below, and pass the function itself (no quotes, no "
            "parentheses).",
            "The index maps each equation to the library functions that implement it; import "
            "the one of Eq 2.6 from the module it names.",
            "Eq 2.6 builds one matrix from three angles (yaw, pitch, roll): the function takes "
            "them as keyword arguments yaw=, pitch=, roll=.")
def check_eq26_function(answer) -> core.CheckResult:
    """Exercise 2: pass the library function that builds the matrix of Eq 2.6 from three angles.

    Compared on random angles with Rz(α)Ry(β)Rx(γ) written out here with numpy."""
    import numpy as np

    def rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def rx(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    if isinstance(answer, str):
        return core.not_yet(repr(answer), "that is a name in quotes; pass the function itself")
    rng = np.random.default_rng()
    for yaw, pitch, roll in rng.uniform(-1.5, 1.5, (5, 3)):
        ok, got = core.call_student(answer, yaw=yaw, pitch=pitch, roll=roll)
        if not ok:
            return core.not_yet("that function", f"calling it with yaw=, pitch=, roll= failed: "
                                f"{got}")
        try:
            got = np.asarray(got, dtype=float).reshape(3, 3)
        except (TypeError, ValueError):
            return core.not_yet("that function", f"it returned {type(got).__name__}, not a "
                                "3×3 matrix")
        if not np.allclose(got, rz(yaw) @ ry(pitch) @ rx(roll), atol=1e-12):
            other = [name for name, m in (("XYZ", rx(roll) @ ry(pitch) @ rz(yaw)),
                                          ("transposed", (rz(yaw) @ ry(pitch) @ rx(roll)).T))
                     if np.allclose(got, m, atol=1e-12)]
            return core.not_yet("that function", "its matrix is not Eq 2.6's"
                                + (f" (it is the {other[0]} one)" if other else ""))
    return core.right(f"{getattr(answer, '__name__', answer)} builds Rz(α)Ry(β)Rx(γ) (Eq 2.6)")


@core.check("In Appendix B the learning rate is one letter; look up 'learning rate'.",
            "The MATLAB of Appendix B is ASCII: Greek letters become Latin look-alikes.",
            "Look for 'Taxa de aprendizado' (learning rate) in the widget's glossary and "
            "symbols.")
def check_learning_rate_name(answer) -> core.CheckResult:
    """Exercise 3: the name of the learning rate η in Appendix B's MATLAB."""
    text = str(answer).strip().strip("`'\"").rstrip(";")
    if text.split("=")[0].strip() == "n":
        return core.right("η is `n = 0.4` in Appendix B (and ζ is `ksi = 5e-4`)")
    if text.lower() in ("eta", "η"):
        return core.not_yet(repr(answer), "that is the symbol's name in the text; the "
                                          "MATLAB names it differently")
    if text == "ksi":
        return core.not_yet(repr(answer), "that is the stopping threshold ζ, not the "
                                          "learning rate")
    return core.not_yet(repr(answer), "it is not the variable of Appendix B's MATLAB that "
                                      "holds the learning rate")
