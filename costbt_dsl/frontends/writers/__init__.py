"""Writers: the IR back to each syntax (``convert`` = read + write).

* :func:`~costbt_dsl.frontends.writers.xml_writer.write_xml`: BehaviorTree.CPP v4 XML with costbt's
  extension elements;
* :func:`~costbt_dsl.frontends.writers.yaml_writer.write_yaml`: costbt's YAML syntax;
* :func:`~costbt_dsl.frontends.writers.cbt_writer.write_cbt`: costbt's DSL.

``python -m costbt_dsl.frontends.writers.sync trees/`` rewrites the ``.yaml`` and ``.cbt`` siblings of
every XML tree in a folder (:mod:`costbt_dsl.frontends.writers.sync`).
"""

from __future__ import annotations

from costbt_dsl.frontends.writers.cbt_writer import write_cbt
from costbt_dsl.frontends.writers.xml_writer import write_xml
from costbt_dsl.frontends.writers.yaml_writer import write_yaml

__all__ = ["write_cbt", "write_xml", "write_yaml"]
