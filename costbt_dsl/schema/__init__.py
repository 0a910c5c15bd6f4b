"""JSON Schema (draft-07) and XSD generated from the node catalogue and the document model.

* :mod:`.json_schema`: the JSON Schema of costbt's YAML syntax (editor completion, checks);
* :mod:`.xsd`: the XSD of BehaviorTree.CPP v4 XML, importing :mod:`.xsd_costbt`'s schema of costbt's
  extension elements;
* :mod:`.sources`: what both read (the catalogue of a document, port texts, reserved names);
* :mod:`.committed`: the generic schemas committed in ``schemas/``; ``python -m costbt_dsl.schema``
  rewrites them.

``costbt schema (--xsd|--json-schema) [FILE]`` (:mod:`costbt_dsl.cli.schema`) prints either, with
FILE's node models declared too.
"""
