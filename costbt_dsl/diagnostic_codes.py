"""Every diagnostic code costbt's front ends and validators emit, with a one-line summary.

Families: ``SRC`` reading a source file, ``XML`` the BT.CPP XML front end, ``BT`` tree structure,
``PORT`` ports and blackboard references, ``SUB`` SubTrees, ``SCR`` scripts, ``ROS`` declared ROS leaves
(``docs/ros2-leaves.md``), ``INT`` internal errors.
A test checks that each code here is emitted by at least one test case.
"""

from __future__ import annotations

CODES: dict[str, str] = {
    # --- reading sources
    "SRC001": "the file cannot be read",
    "SRC002": "the file's syntax is not supported (yet)",
    # --- XML front end
    "XML001": "malformed XML",
    "XML002": "the file is not valid UTF-8",
    "XML003": "the document is empty",
    "XML004": "the file is too large to read",
    "XML005": "DOCTYPE or entity declarations are not allowed",
    "XML006": "the root element is not <root>",
    "XML007": "no BTCPP_format attribute: the file is read as BT.CPP v3 (warning)",
    "XML008": 'BTCPP_format is not "4" and is read as 4 anyway (warning)',
    "XML009": "more than one <TreeNodesModel> in a file",
    "XML010": "an unknown element under <root> is ignored (warning)",
    "XML011": "text content is ignored (warning)",
    "XML020": "<include> without a path",
    "XML021": "an included file cannot be read",
    "XML022": "files include each other in a cycle",
    "XML023": "<include ros_pkg> needs ROS, which costbt does not have",
    "XML024": "ros_pkg is ignored for an absolute include path (warning)",
    "XML030": "<BehaviorTree> without ID while <root> has several children",
    "XML031": "<BehaviorTree> does not have exactly one child node",
    "XML032": "an explicit <Action>/<Condition>/<Control>/<Decorator>/<SubTree> element without ID",
    "XML033": "a compact node element carries an ID attribute",
    "XML040": "a <TreeNodesModel> entry without ID",
    "XML041": "an unknown element in <TreeNodesModel> is ignored (warning)",
    "XML042": "a <TreeNodesModel> port without a name",
    "XML050": "a v3 node name is read as its v4 name (warning)",
    "XML051": "a v3 SubTree attribute is read as _autoremap (warning)",
    "XML052": "v3 SubTree key-to-key remapping is read as {key} remapping (warning)",
    "XML053": "a file costbt wrote lost its costbt: elements (tasks or ROS leaf declarations) (warning)",
    # --- structure
    "BT101": "wrong number of children for the node's kind",
    "BT102": "wrong number of children for IfThenElse/WhileDoElse/SwitchN (BT.CPP checks when ticking)",
    "BT103": "unknown node type (or a v3 node that v4 removed or renamed)",
    "BT104": "unknown node type accepted as a permissive node with --allow-unknown (warning)",
    "BT105": "a BehaviorTree ID used as a node element instead of <SubTree ID>",
    "BT106": "explicit <Action ID> directly under ReactiveSequence, which BT.CPP 4.7+ rejects (warning)",
    "BT107": "more than one AsyncSequence child of a ReactiveSequence",
    "BT108": "nodes nested more than 256 levels deep",
    "BT109": "invalid node type name",
    "BT120": "a tree ID is defined twice; the later definition wins (warning)",
    "BT121": "invalid tree ID",
    "BT122": "a tree ID with spaces, which BT.CPP 4.8.4+ rejects and costbt accepts (warning)",
    "BT123": "a tree ID that is the name of a node type",
    "BT124": "main_tree_to_execute names no tree",
    "BT125": "several trees and no main_tree_to_execute: the first tree is used (warning)",
    # --- ports
    "PORT201": "an attribute names a port the node type does not have",
    "PORT202": "a required input port is not set; the node fails when ticked (warning)",
    "PORT203": "a literal cannot be converted to the port's type",
    "PORT204": "a malformed blackboard reference: {}, spaces inside braces, unbalanced braces (warning)",
    "PORT205": "@key without braces is literal text, not a root blackboard reference (warning)",
    "PORT206": "two ports of different types use one blackboard entry",
    "PORT207": "an attribute that is not a valid port name is ignored (warning)",
    "PORT208": "_autoremap outside a SubTree is ignored (warning)",
    "PORT209": "a SubTree model port with an invalid name",
    "PORT210": "a node model port with an invalid name (warning)",
    # --- subtrees
    "SUB301": "SubTree calls a tree that is not defined",
    "SUB302": "recursive SubTree (a tree calls itself directly or indirectly)",
    "SUB303": "SubTree calls nested more than 256 deep",
    "SUB304": "a SubTree remapping attribute that is not a valid port name",
    "SUB305": "_autoremap is not a bool",
    "SUB306": "a mandatory port of the SubTree's model is not remapped",
    "SUB307": "two SubTree calls in one tree with the same name (duplicate path)",
    "SUB308": "<SubTree ID> names a node type",
    "SUB309": "a tree expands to more than 100,000 node instances through its SubTree calls",
    # --- scripts
    "SCR401": "script syntax error",
    "SCR402": "Script, ScriptCondition or Precondition without its script",
    "SCR403": "an empty script",
    "SCR404": "a script longer than 100,000 characters",
    # --- cost-ordered nodes (the document-level COST0xx codes are in costbt_dsl.cost.check.CODES,
    # --- the extension elements' TASK0xx codes in costbt_dsl.frontends.xml_costbt.CODES,
    # --- the DSL's CBT0xx codes in costbt_dsl.frontends.cbt_frontend.CODES)
    "COST040": "a SequenceCosts/FallbackCosts tasks port names a task the document does not declare",
    "COST041": "a SequenceCosts/FallbackCosts tasks port lists a different number of ids than it has children",
    # --- declared ROS leaves (costbt_dsl.validate.ros; the interface files' ROS00x codes and the checks
    # --- against the interface types, ROS2xx, are the ros2 backend's: costbt_backends.ros2)
    "ROS401": "a declared ROS leaf of an unknown kind (action, service, publisher, subscriber)",
    "ROS402": "a declared ROS leaf's ID is not a valid node ID",
    "ROS403": "a ROS leaf ID is declared twice",
    "ROS404": "a ROS leaf ID that is a built-in or registered node, a tree or a TreeNodesModel entry",
    "ROS405": "an action, service or topic name that breaks the ROS 2 name rules",
    "ROS406": "an interface type that is not pkg/action|srv|msg/Name (or pkg/Name) for the leaf's kind",
    "ROS407": "an option the leaf's kind does not have",
    "ROS408": "an option or interface setting with a bad value (seconds below 0, an unknown QoS profile or distro)",
    "ROS409": "a mapped port name that BT.CPP forbids or reserves",
    "ROS410": "a port mapped twice (or mapped onto the port that names the action, service or topic)",
    "ROS411": "a port role the leaf's kind does not have (or a default on an output)",
    "ROS412": "a field path that is not a dotted path of field names",
    # --- internal
    "INT001": "internal error in costbt (please report it)",
}
