"""The thesis's 38 figures: caption (as printed, and in English) and what the package makes.

``KIND`` says how the package's counterpart comes about:

* ``"reproduced"`` — computed from data, a simulation or a run of the emulated prototype (the
  thesis's figure showed a result; ours recomputes it);
* ``"drawn"`` — an explanatory drawing, drawn from the model or the physics;
* ``"rendering"`` — the thesis showed a photo; ours is a rendering of what it showed, and says so.

Used by ``tools/figure_index.py`` to write ``figures/INDEX.md`` (the notebook and the function
that make each figure are found by scanning the notebooks, not listed here).
"""
from __future__ import annotations

from typing import NamedTuple

__all__ = ["ThesisFigure", "CATALOG", "KINDS"]

KINDS = ("reproduced", "drawn", "rendering")


class ThesisFigure(NamedTuple):
    number: int
    caption_pt: str
    """As printed in the thesis's list of figures (extracted text)."""
    caption_en: str
    kind: str


_ROWS = [
    (1, "Sistema de coordenadas horizontal-topocêntrico.",
     "Horizontal–topocentric coordinate system.", "drawn"),
    (2, "Manipulador Robótico e seus aspectos construtivos",
     "Robotic manipulator and its construction", "drawn"),
    (3, "Exemplo transformação homogênea.", "Homogeneous transformation example.", "drawn"),
    (4, "Composição da transformação rotacional ZYX.",
     "Composition of the ZYX rotation.", "drawn"),
    (5, "Ilustração exemplificando a Equação 2.8", "Illustration of Equation 2.8", "drawn"),
    (6, "Exemplo Denavit-Hartenberg", "Denavit–Hartenberg example", "drawn"),
    (7, "Modelagem do Manipulador Antropomórfico RRR",
     "Model of the anthropomorphic RRR manipulator", "drawn"),
    (8, "Cinemática de Orientação RRR", "Orientation kinematics of the RRR", "reproduced"),
    (9, "Princípio de funcionamento de um acelerômetro",
     "Working principle of an accelerometer", "drawn"),
    (10, "MEMS Gyros", "MEMS gyros", "drawn"),
    (11, "Decomposição do Vetor Gravidade", "Decomposition of the gravity vector", "drawn"),
    (12, "Distribuição Gaussiana", "Gaussian distribution", "drawn"),
    (13, "Algoritmo recursivo de Kalman", "Kalman's recursive algorithm", "drawn"),
    (14, "Cadeia Cinemática do Manipulador Proposto.",
     "Kinematic chain of the proposed manipulator.", "drawn"),
    (15, "Arduino UNO.", "Arduino UNO.", "rendering"),
    (16, "HS-422", "HS-422", "rendering"),
    (17, "Controle de posição do servomotor HS-422 por PWM",
     "Position control of the HS-422 servo by PWM", "reproduced"),
    (18, "Módulo IMU GY-87", "GY-87 IMU module", "rendering"),
    (19, "Rede I2C", "I2C network", "reproduced"),
    (20, "Protótipo de Manipulador RRR", "RRR manipulator prototype", "rendering"),
    (21, "Processo de atuação para apontamento automático",
     "Actuation process for automatic pointing", "reproduced"),
    (22, "Simulação 1", "Simulation 1", "reproduced"),
    (23, "Evolução do apontamento do <i>end-effector</i>",
     "Evolution of the end-effector's pointing", "reproduced"),
    (24, "Simulação com variação da base. Eixo x: iteração / Eixo y: radianos",
     "Simulation with base variation. x axis: iteration / y axis: radians", "reproduced"),
    (25, "Tempo e Erro para $\\eta = 0.4$ e $\\zeta = 5e^{-4}$",
     "Time and error for η = 0.4 and ζ = 5·10⁻⁴", "reproduced"),
    (26, "Tempo e Erro para $\\eta = 0.85$ e $\\zeta = 8e^{-4}$",
     "Time and error for η = 0.85 and ζ = 8·10⁻⁴", "reproduced"),
    (27, "Saídas ADC do GY-87", "ADC outputs of the GY-87", "reproduced"),
    (28, "Teste da Estimção de Orientação", "Orientation estimation test", "reproduced"),
    (29, "Parâmetros Estocásticos de γ , β e α , 50 amostra",
     "Stochastic parameters of γ, β and α, 50 samples", "reproduced"),
    (30, "Parâmetros Estocásticos de γ , β e α , 200 amostras",
     "Stochastic parameters of γ, β and α, 200 samples", "reproduced"),
    (31, "Erros das Medidas", "Measurement errors", "reproduced"),
    (32, "Filtro com a matriz Q subdimensionada e sem uso do giroscópio",
     "Filter with an undersized Q and without the gyroscope", "reproduced"),
    (33, "Filtro com a matriz Q subdimensionada e com uso do giroscópio",
     "Filter with an undersized Q and with the gyroscope", "reproduced"),
    (34, "Filtro com a matriz Q superdimensionada", "Filter with an oversized Q", "reproduced"),
    (35, "Resultado final do filtro", "Final result of the filter", "reproduced"),
    (36, "Dinâmica do <i>Bias</i>", "Bias dynamics", "reproduced"),
    (37, "Resultado Experimental", "Experimental result", "rendering"),
    (38, "Resultado Experimental - Comprovação", "Experimental result – verification",
     "reproduced"),
]
CATALOG: dict[int, ThesisFigure] = {r[0]: ThesisFigure(*r) for r in _ROWS}
"""Figure number → :class:`ThesisFigure`, for the thesis's figures 1–38."""
