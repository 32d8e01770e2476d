"""Hertz contact of the tribometer pin against Table 3.2 and closed forms (Johnson 1985)."""

from __future__ import annotations

from ..contact import effective_modulus, material_pair, sphere_on_flat
from . import check

NORMAL_FORCE = 5.0  # [N] Table 3.2


def _tribometer_contact():
    """Table 3.2 from the SPA-tribometer preset: its [contact.geometry] (R30 × 10 mm composite
    cylinder pin on a coated Ti-6Al-4V pad) pressed by its 5 N preload."""
    from ..config import load_preset

    contact = load_preset("SPA-tribometer").contact
    return contact.geometry.hertz(contact.normal_force)


@check("table3.2-mean-pressure", quantity="tribometer pin mean contact pressure",
       source="thesis Table 3.2", reference=6.9e6, unit="MPa", rel_tol=0.03)
def _():
    return _tribometer_contact().mean_pressure


@check("table3.2-max-pressure", quantity="tribometer pin maximum contact pressure",
       source="thesis Table 3.2", reference=8.8e6, unit="MPa", rel_tol=0.03)
def _():
    return _tribometer_contact().max_pressure


@check("table3.2-contact-width", quantity="tribometer pin contact width 2b",
       source="thesis Table 3.2 (rounded to 70 µm; its pressures imply 72.3 µm)",
       reference=70e-6, unit="µm", rel_tol=0.035)
def _():
    return _tribometer_contact().contact_width


# E* from Table 3.2's constants (composite 14 GPa, ν 0.39; Ti-6Al-4V 114 GPa, ν 0.33).
TABLE_3_2_MODULUS = 1 / ((1 - 0.39**2) / 14e9 + (1 - 0.33**2) / 114e9)


@check("hertz-effective-modulus", quantity="E* of composite on Ti-6Al-4V",
       source="Johnson (1985) Eq.4.22 with Table 3.2 constants", reference=TABLE_3_2_MODULUS,
       unit="GPa", rel_tol=1e-9)
def _():
    return effective_modulus(*material_pair("composite/ti6al4v"))


@check("appendixA-sphere-contact-radius",
       quantity="Appendix A sphere (R 300 mm, 5 N) contact radius",
       source="Hertz: a = (3FR/4E*)^(1/3) (Johnson 1985 Eq.4.22)",
       reference=(3 * NORMAL_FORCE * 0.3 / (4 * TABLE_3_2_MODULUS)) ** (1 / 3), unit="µm",
       rel_tol=1e-9)
def _():
    return sphere_on_flat(300e-3, NORMAL_FORCE, *material_pair("composite/ti6al4v")).half_width


@check("mindlin-stiffness-ratio", quantity="tangential/normal stiffness, identical steel spheres",
       source="Mindlin (1949): k_t/k_n = 2(1 − ν)/(2 − ν)", reference=2 * 0.7 / 1.7, unit="",
       rel_tol=1e-9)
def _():
    from ..contact import Material

    steel = Material("steel", "steel", 210e9, 0.3, "Mindlin benchmark")
    contact = sphere_on_flat(10e-3, 10.0, steel, steel)
    return contact.tangential_stiffness / contact.normal_stiffness
