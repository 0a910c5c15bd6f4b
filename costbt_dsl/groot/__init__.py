"""Groot2 interop: what Groot2 and BehaviorTree.CPP 4.10 expect from a costbt run.

* :mod:`costbt_dsl.groot.tree_xml`: the tree XML exactly as BT.CPP's ``WriteTreeToXML`` writes it
  (node UIDs in BT.CPP's order, full paths, one ``<BehaviorTree>`` per subtree instance, the node
  models), shared by the ``.btlog`` writer and a live Groot2 server;
* :mod:`costbt_dsl.groot.btlog`: the FileLogger2 ``.btlog`` writer, a run observer.

Nothing here imports a third-party package: the ``.btlog`` format needs the standard library only.
"""
