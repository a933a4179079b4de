"""Cell files: one loader for the whole project (docs/architecture.md §6; thesis §4.1.3, §4.3; ``docs/cell.md``).

``load_cell(path)`` reads a cell file once and returns the frozen, validated
:class:`NominalCell` the software works from; the planner's
:class:`~somass.planner.cellfile.PlannerCell` and the checker's
:class:`~somass.lang.cellnames.CellNames` are views of it.  The simulator
reads what the software must never see (truth ranges, error models, camera
placement) from the same :class:`CellDocument` through the same
:class:`~somass.cellfile.schema.Reader`.  Every mistake is one
:class:`CellFileError`: ``PATH:LINE:COL: error: field F: message``.

The package imports only the standard library, :mod:`somass.geometry`,
:mod:`somass.devices` and :mod:`somass.boundedread`, so ``sim/`` may import it.
"""
from somass.cellfile.errors import CellFileError
from somass.cellfile.load import (CellDocument, devices_of, document_from_mapping, load_cell, nominal_cell, parse_cell,
                                  parse_document, read_document)
from somass.cellfile.nominal import DeviceDecl, EdgeShape, HeadDecl, NominalCell, PartDesc, RegraspDesc

__all__ = ["CellDocument", "CellFileError", "DeviceDecl", "EdgeShape", "HeadDecl", "NominalCell", "PartDesc",
           "RegraspDesc", "devices_of", "document_from_mapping", "load_cell", "nominal_cell", "parse_cell", "parse_document",
           "read_document"]
