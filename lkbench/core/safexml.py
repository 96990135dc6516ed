"""One XML parser configuration for every file lkbench reads (scenarios, SUMO's plain
XML): no DTD, no entities, no network, no huge trees, so that a hostile file cannot
reach the network or exhaust memory."""

from __future__ import annotations

from lxml import etree


def safe_parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_pis=True,
    )
