"""The slender steel strip used by the large-deflection tests.

L = 2 m, 0.01 m x 0.01 m square, E = 2.07e11 Pa, rho = 7800 kg/m^3: slenderness
L/r = 693, so axial strain under the Mattiasson loads (lam <= 10) stays below 2.1e-5
and the inextensible elastica is the reference.
"""
STRAINS = ("elastic-line", "green")

LENGTH = 2.0
SIDE = 0.01
AREA = SIDE**2
SECOND_MOMENT = SIDE**4 / 12.0
YOUNG = 2.07e11
DENSITY = 7800.0
EI = YOUNG * SECOND_MOMENT
EA = YOUNG * AREA
