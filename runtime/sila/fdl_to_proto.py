#!/usr/bin/python3
"""The .proto of a SiLA 2 feature from its Feature Definition (FDL), by the mapping rules of
SiLA 2 Part B: the build runs it on every FDL labseq serves, so the two cannot drift.

    fdl_to_proto.py FEATURE.sila.xml OUT.proto

Standard library only (xml.etree). The mapping:
  package sila2.<originator>.<category>.<feature id lowercase>.v<major feature version>
  non-observable command C   rpc C(C_Parameters) returns (C_Responses)
  observable command C       rpc C(C_Parameters) returns (CommandConfirmation),
                             rpc C_Info(CommandExecutionUUID) returns (stream ExecutionInfo),
                             rpc C_Intermediate(...) returns (stream C_IntermediateResponses) if it has any,
                             rpc C_Result(CommandExecutionUUID) returns (C_Responses)
  property P                 rpc Get_P / Subscribe_P (observable: stream) with P_Parameters/_Responses
  metadata M                 rpc Get_FCPAffectedByMetadata_M, message Metadata_M { <type> M = 1; }
  data type definition T     message DataType_T { <type> T = 1; }
  basic types                sila2.org.silastandard.<Basic>; List -> repeated; Constrained -> its type;
                             Structure -> a message <Identifier>_Struct nested in the one that uses it.
"""
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.sila-standard.org}"
FW = "sila2.org.silastandard"


class FdlError(Exception):
    pass


def child(node, name, required=True):
    c = node.find(NS + name)
    if c is None and required:
        raise FdlError(f"<{node.tag.replace(NS, '')}> has no <{name}>")
    return c


def text(node, name):
    return child(node, name).text.strip()


class Message:
    """One protobuf message: its fields in order and the structure messages nested in it."""

    def __init__(self, name):
        self.name = name
        self.fields = []  # (repeated, type, name)
        self.nested = []

    def render(self, indent=""):
        out = [f"{indent}message {self.name} {{"]
        for n in self.nested:
            out.extend(n.render(indent + "  "))
        for number, (repeated, type_, name) in enumerate(self.fields, 1):
            out.append(f"{indent}  {'repeated ' if repeated else ''}{type_} {name} = {number};")
        out.append(f"{indent}}}")
        return out


def field_type(data_type, identifier, owner, package):
    """(repeated, type name) of a <DataType>; a structure becomes a message nested in `owner`."""
    basic = child(data_type, "Basic", False)
    if basic is not None:
        return False, f"{FW}.{basic.text.strip()}"
    ref = child(data_type, "DataTypeIdentifier", False)
    if ref is not None:
        return False, f"{package}.DataType_{ref.text.strip()}"
    lst = child(data_type, "List", False)
    if lst is not None:
        repeated, inner = field_type(child(lst, "DataType"), identifier, owner, package)
        if repeated:
            raise FdlError(f"'{identifier}': a list of lists has no protobuf mapping (wrap the inner list in a structure)")
        return True, inner
    constrained = child(data_type, "Constrained", False)
    if constrained is not None:
        return field_type(child(constrained, "DataType"), identifier, owner, package)
    structure = child(data_type, "Structure", False)
    if structure is not None:
        struct = Message(f"{identifier}_Struct")
        for element in structure.findall(NS + "Element"):
            add_field(struct, element, package)
        owner.nested.append(struct)
        return False, struct.name
    raise FdlError(f"'{identifier}': unknown data type {[c.tag.replace(NS, '') for c in data_type]}")


def add_field(message, element, package):
    identifier = text(element, "Identifier")
    repeated, type_ = field_type(child(element, "DataType"), identifier, message, package)
    message.fields.append((repeated, type_, identifier))


def message_of(name, elements, package):
    m = Message(name)
    for e in elements:
        add_field(m, e, package)
    return m


def convert(root):
    if root.tag != NS + "Feature":
        raise FdlError(f"the root element is <{root.tag}>, not a SiLA <Feature>")
    feature = text(root, "Identifier")
    major = root.get("FeatureVersion", "").split(".")[0]
    originator, category = root.get("Originator"), root.get("Category", "none")
    if not major.isdigit() or not originator:
        raise FdlError("the <Feature> needs an Originator and a FeatureVersion such as 1.0")
    package = f"sila2.{originator}.{category}.{feature.lower()}.v{major}"
    messages, rpcs = [], []

    for dt in root.findall(NS + "DataTypeDefinition"):
        messages.append(message_of(f"DataType_{text(dt, 'Identifier')}", [dt], package))

    for cmd in root.findall(NS + "Command"):
        name = text(cmd, "Identifier")
        observable = text(cmd, "Observable") == "Yes"
        messages.append(message_of(f"{name}_Parameters", cmd.findall(NS + "Parameter"), package))
        messages.append(message_of(f"{name}_Responses", cmd.findall(NS + "Response"), package))
        intermediate = cmd.findall(NS + "IntermediateResponse")
        if intermediate:
            if not observable:
                raise FdlError(f"command '{name}': intermediate responses need an observable command")
            messages.append(message_of(f"{name}_IntermediateResponses", intermediate, package))
        if observable:
            rpcs.append(f"rpc {name}({name}_Parameters) returns ({FW}.CommandConfirmation) {{}}")
            rpcs.append(f"rpc {name}_Info({FW}.CommandExecutionUUID) returns (stream {FW}.ExecutionInfo) {{}}")
            if intermediate:
                rpcs.append(f"rpc {name}_Intermediate({FW}.CommandExecutionUUID) returns (stream {name}_IntermediateResponses) {{}}")
            rpcs.append(f"rpc {name}_Result({FW}.CommandExecutionUUID) returns ({name}_Responses) {{}}")
        else:
            rpcs.append(f"rpc {name}({name}_Parameters) returns ({name}_Responses) {{}}")

    for prop in root.findall(NS + "Property"):
        name = text(prop, "Identifier")
        verb = "Subscribe" if text(prop, "Observable") == "Yes" else "Get"
        messages.append(Message(f"{verb}_{name}_Parameters"))
        messages.append(message_of(f"{verb}_{name}_Responses", [prop], package))
        stream = "stream " if verb == "Subscribe" else ""
        rpcs.append(f"rpc {verb}_{name}({verb}_{name}_Parameters) returns ({stream}{verb}_{name}_Responses) {{}}")

    for meta in root.findall(NS + "Metadata"):
        name = text(meta, "Identifier")
        messages.append(Message(f"Get_FCPAffectedByMetadata_{name}_Parameters"))
        affected = Message(f"Get_FCPAffectedByMetadata_{name}_Responses")
        affected.fields.append((True, f"{FW}.String", "AffectedCalls"))
        messages.append(affected)
        messages.append(message_of(f"Metadata_{name}", [meta], package))
        rpcs.append(f"rpc Get_FCPAffectedByMetadata_{name}(Get_FCPAffectedByMetadata_{name}_Parameters) "
                    f"returns (Get_FCPAffectedByMetadata_{name}_Responses) {{}}")

    out = ["// Generated from the feature definition by runtime/sila/fdl_to_proto.py (SiLA 2 Part B). Do not edit.",
           'syntax = "proto3";', "", 'import "SiLAFramework.proto";', "", f"package {package};", "",
           f"service {feature} {{"]
    out += [f"  {r}" for r in rpcs]
    out.append("}")
    for m in messages:
        out.append("")
        out += m.render()
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: fdl_to_proto.py FEATURE.sila.xml OUT.proto\n")
        return 2
    try:
        proto = convert(ET.parse(argv[1]).getroot())
    except (FdlError, ET.ParseError, AttributeError) as e:
        sys.stderr.write(f"{argv[1]}: {e}\n")
        return 1
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write(proto)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
