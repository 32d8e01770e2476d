"""Embedded modal FEM: mass accounting, Euler-Bernoulli, the tribometer's notch, input decks."""

from dataclasses import replace

import numpy as np
import pytest

from stickslip.errors import ConfigError, FileFormatError
from stickslip.fem.deck import parse_inp, write_inp
from stickslip.fem.geometries import load_geometry
from stickslip.fem.solver import frequency_analysis
from stickslip.structure.modal import cempf

RHO = 7800.0  # cantilever.toml: steel


def block(element="C3D20", divisions=(2, 1, 1), **parameters):
    sizes = {"length": "12 mm", "height": "3 mm", "width": "2 mm", **parameters}
    return load_geometry("cantilever", {**sizes, "divisions": list(divisions), "element": element})


@pytest.mark.parametrize("element", ["C3D8", "C3D20", "C3D10"])
def test_effective_masses_of_all_modes_add_up_to_the_unconstrained_mass(element):
    deck = block(element).deck
    free_dofs = 3 * (len(deck.node_ids) - len(deck.nsets["BASE"]))
    modes = frequency_analysis(deck, free_dofs, dense=True, reference_point=(0.004, 0.0, 0.001))
    assert modes.effective_mass.sum(axis=0) == pytest.approx(modes.total_mass, rel=1e-9)
    # The clamped nodes' share of the consistent mass is not part of it.
    assert modes.total_mass[0] < RHO * 12e-3 * 3e-3 * 2e-3


def test_a_free_block_has_six_rigid_modes_carrying_its_mass_and_inertia():
    L, h, w = 12e-3, 3e-3, 2e-3
    deck = block("C3D20", (1, 1, 1)).deck
    deck.fixed.clear()
    centroid = (L / 2, 0.0, w / 2)
    modes = frequency_analysis(deck, 60, reference_point=centroid)
    assert np.all(modes.frequencies[:6] < 1.0) and modes.frequencies[6] > 1e4  # round-off
    mass = RHO * L * h * w
    inertia = mass / 12 * np.array([h**2 + w**2, L**2 + w**2, L**2 + h**2])
    assert modes.total_mass == pytest.approx(np.concatenate([[mass] * 3, inertia]), rel=1e-10)
    assert modes.effective_mass[:6].sum(axis=0) == pytest.approx(modes.total_mass, rel=1e-8)


def test_rotational_factors_move_with_the_reference_point():
    deck = block("C3D8", (3, 1, 1)).deck
    point = np.array([0.01, -0.002, 0.003])
    direct = frequency_analysis(deck, 6, reference_point=point)
    shifted = frequency_analysis(deck, 6).about(point)
    assert shifted.participation == pytest.approx(direct.participation, rel=1e-8, abs=1e-12)
    assert shifted.effective_mass == pytest.approx(direct.effective_mass, rel=1e-8, abs=1e-18)


def test_slender_cantilever_converges_to_euler_bernoulli():
    """f1 = (1.8751²/2π) sqrt(E I / (ρ A L⁴)); L/h = 25. The 3-D clamp (Poisson effect at the
    fixed face) and shear make the solid stiffer; the error falls with the mesh and is < 1 %
    with 16 C3D20 elements along the beam."""
    E, h, L = 210e9, 2e-3, 50e-3
    euler_bernoulli = 1.8751**2 / (2 * np.pi) * np.sqrt(E * h**2 / (12 * RHO * L**4))
    errors = []
    for cells in (4, 8, 16):
        deck = load_geometry("cantilever", {"divisions": [cells, 1, 1]}).deck
        first = frequency_analysis(deck, 2).frequencies
        assert first[0] == pytest.approx(first[1], rel=1e-9)  # square section: a bending pair
        errors.append(first[0] / euler_bernoulli - 1)
    assert errors[0] > errors[1] > errors[2] > 0
    assert errors[2] < 0.01


def notch_energy_fraction(deck, frequencies, n_modes):
    """Share of each mode's strain energy stored in the notch, from the sensitivity of ω² to the
    notch's Young modulus: K is linear in E, so d(ω²)/ω² = fraction · dE/E."""
    material = deck.materials["OSCILLATING_MASS"]
    step = 1e-3
    stiffer = replace(material, name="STIFFER_NOTCH",
                      youngs_modulus=material.youngs_modulus * (1 + step))
    perturbed = replace(deck, materials={**deck.materials, stiffer.name: stiffer},
                        sections=[(elset, stiffer.name if elset == "NOTCH" else name)
                                  for elset, name in deck.sections])
    shifted = frequency_analysis(perturbed, n_modes).frequencies
    return ((shifted / frequencies) ** 2 - 1) / step


def test_tribometer_notch_bends_below_the_first_actuation_mode():
    """§3.1.1.4 and Table 5.4: the notch hinge gives a low mode (361 Hz in the thesis' FEM, 370 Hz
    measured) below the translation mode (~730 Hz). Here the notch-bending mode is the mode below
    the actuation mode that moves most mass along x; it stores much of its strain energy in the
    notch (so does the lower sway of the actuator, which bends the notch with it, at 85 Hz); the
    actuation mode carries most mass along x and hardly strains the notch."""
    geometry = load_geometry("tribometer")
    modes = frequency_analysis(geometry.deck, 8)
    energy = notch_energy_fraction(geometry.deck, modes.frequencies, 8)
    along_x = modes.effective_mass[:, 0]
    actuation = int(np.argmax(along_x))
    notch_bending = int(np.argmax(along_x[:actuation]))
    assert energy[notch_bending] > 0.3 and energy[actuation] < 0.05
    assert modes.frequencies[notch_bending] == pytest.approx(361.0, rel=0.05)  # Table 5.4
    # It moves mass along the actuation axis (the pin is off the thrust axis), so the CEMPF keeps
    # it with the actuation mode, as Fig.5.16 does.
    assert modes.effective_mass[notch_bending, 0] > 0.1 * modes.total_mass[0]
    model = geometry.modal_model(8)
    assert set(cempf(model).retained(0.6)) == {notch_bending + 1, actuation + 1}


DECK = """\
** a 2 x 1 x 1 C3D20 block written by hand: comments, continuation lines, GENERATE, set names
*HEADING
hand-written block
*NODE, NSET=ALL
{nodes}
*ELEMENT, TYPE=C3D20, ELSET=BLOCK
{elements}
*NSET, NSET=LEFT, GENERATE
1, 9, 1
*NSET, NSET=CLAMP
LEFT
*MATERIAL, NAME=Steel
*ELASTIC
210e9, 0.3
*DENSITY
7800.
*SOLID SECTION, ELSET=BLOCK, MATERIAL=STEEL
*BOUNDARY
CLAMP, ENCASTRE
*STEP
*FREQUENCY
5
*NODE FILE
U
*END STEP
"""


def hand_deck(tmp_path):
    """Nodes on a 5 x 3 x 3 grid (x-major, so x = 0 holds nodes 1-9) - the quadratic block."""
    L, h, w = 12e-3, 3e-3, 2e-3
    grid = {}
    lines = []
    for i, x in enumerate(np.linspace(0, L, 5)):
        for j, y in enumerate(np.linspace(-h / 2, h / 2, 3)):
            for k, z in enumerate(np.linspace(0, w, 3)):
                grid[i, j, k] = len(grid) + 1
                lines.append(f"{grid[i, j, k]}, {x:.9g}, {y:.9g}, {z:.9g}")
    elements = []
    for e, i in enumerate((0, 2), start=1):
        c = [grid[a] for a in [(i, 0, 0), (i + 2, 0, 0), (i + 2, 2, 0), (i, 2, 0),
                               (i, 0, 2), (i + 2, 0, 2), (i + 2, 2, 2), (i, 2, 2)]]
        m = [grid[a] for a in [(i + 1, 0, 0), (i + 2, 1, 0), (i + 1, 2, 0), (i, 1, 0),
                               (i + 1, 0, 2), (i + 2, 1, 2), (i + 1, 2, 2), (i, 1, 2),
                               (i, 0, 1), (i + 2, 0, 1), (i + 2, 2, 1), (i, 2, 1)]]
        values = [e] + c + m
        elements.append(", ".join(map(str, values[:16])) + ",\n" + ", ".join(map(str, values[16:])))
    path = tmp_path / "block.inp"
    path.write_text(DECK.format(nodes="\n".join(lines), elements="\n".join(elements)))
    return path


def test_a_hand_written_deck_gives_the_modes_of_the_same_geometry(tmp_path):
    deck = parse_inp(hand_deck(tmp_path))
    assert deck.n_modes == 5 and deck.element_type == "C3D20"
    assert sorted(deck.nsets["CLAMP"]) == list(range(1, 10))
    from_deck = frequency_analysis(deck)
    from_geometry = frequency_analysis(block("C3D20", (2, 1, 1)).deck, 5)
    assert from_deck.frequencies == pytest.approx(from_geometry.frequencies, rel=1e-10)
    assert from_deck.effective_mass == pytest.approx(from_geometry.effective_mass, rel=1e-8,
                                                     abs=1e-20)


def test_write_inp_round_trip(tmp_path):
    geometry = load_geometry("tribometer")
    again = parse_inp(write_inp(geometry.deck, tmp_path / "tribometer.inp", n_modes=3))
    # The preload spring's equivalent mass (§5.2) is a layer of its own fictive density.
    assert again.n_modes == 3 and set(again.materials) == {"ACTUATOR", "OSCILLATING_MASS",
                                                            "PRELOAD"}
    assert set(again.elsets) == {"ACTUATOR", "ROOT", "NOTCH", "HEAD", "PRELOAD"}
    # 12 significant digits in the deck; the soft actuator block against the thin Ti neck (E ratio
    # 1e3, 0.1 mm cells) amplifies that round-off to ~1e-8 on the lowest mode.
    assert frequency_analysis(again).frequencies == pytest.approx(
        frequency_analysis(geometry.deck, 3).frequencies, rel=1e-7)


@pytest.mark.parametrize("edit, message", [
    (("*STEP", "*CLOAD\n1, 2, 1.0\n*STEP"), r"block.inp:\d+: keyword \*CLOAD is not supported"),
    (("TYPE=C3D20,", "TYPE=C3D20R,"), "element type C3D20R is not supported"),
    (("CLAMP, ENCASTRE", "CLAMP, 1, 3, 0.001"), "prescribed non-zero displacements"),
    (("CLAMP, ENCASTRE", "CLAMP, 1, 7"), "degrees of freedom 1-7 are not 1-6"),
    (("*ELASTIC\n", "*ELASTIC, TYPE=ORTHO\n"), "isotropic only"),
    (("ELSET=BLOCK, MATERIAL=STEEL", "ELSET=BLOCK, MATERIAL=TITANIUM"), "unknown material"),
    (("1, 9, 1", "1, 9, 1\n*NSET, NSET=BAD\nNOWHERE"), "unknown set 'NOWHERE'"),
])
def test_deck_errors_are_one_line_and_name_the_place(tmp_path, edit, message):
    path = hand_deck(tmp_path)
    path.write_text(path.read_text().replace(*edit, 1))
    with pytest.raises(ConfigError, match=message) as error:
        parse_inp(path)
    assert "\n" not in str(error.value)


def test_an_element_on_a_missing_node_is_refused(tmp_path):
    path = hand_deck(tmp_path)
    text = path.read_text()
    path.write_text(text.replace("*ELEMENT, TYPE=C3D20, ELSET=BLOCK\n1, 1,",
                                 "*ELEMENT, TYPE=C3D20, ELSET=BLOCK\n1, 999,"))
    with pytest.raises(ConfigError, match="node 999 is not in the mesh"):
        parse_inp(path)


def test_a_curved_quadratic_element_is_refused(tmp_path):
    deck = block("C3D20", (1, 1, 1)).deck
    deck.coordinates[-1] += 1e-4  # move a mid-side node off its edge
    with pytest.raises(ConfigError, match="not at its edge's midpoint"):
        frequency_analysis(deck, 3)


def test_a_file_that_is_not_a_deck(tmp_path):
    path = tmp_path / "notes.inp"
    path.write_text("mode 1 at 2.4 kHz\n")
    with pytest.raises(FileFormatError, match="not an input deck"):
        parse_inp(path)


def test_geometry_parameters_are_checked():
    with pytest.raises(ConfigError, match="unknown .*notched_oscillator parameter 'notch_depth'"):
        load_geometry("tribometer", {"notch_depth": "1 mm"})
    with pytest.raises(ConfigError, match="unknown geometry 'apa120'"):
        load_geometry("apa120")
    with pytest.raises(ConfigError, match="notch_thickness: .*wrong dimension"):
        load_geometry("tribometer", {"notch_thickness": "3 kg"})
