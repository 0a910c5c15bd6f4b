"""An independent ``.btlog`` reader for the tests (written from the format's tables, not from the writer)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass


@dataclass
class Log:
    """A parsed file: the XML text, ``t0``, whole records (dt, uid, status) and the bytes of a cut record."""

    xml: str
    t0: int
    records: list[tuple[int, int, int]]
    trailing: int

    def uids(self) -> dict[int, ET.Element]:
        """Every element with a ``_uid`` in the XML, by UID."""
        return {int(e.attrib["_uid"]): e for e in ET.fromstring(self.xml).iter() if "_uid" in e.attrib}


def read_log(data: bytes) -> Log:
    """Parse ``data``; an AssertionError when the header is wrong."""
    assert data[:18] == b"BTCPP4-FileLogger2", data[:18]
    assert data[18] == 1
    xml_len = int.from_bytes(data[19:23], "little", signed=True)
    assert 0 < xml_len <= len(data) - 31
    xml = data[23 : 23 + xml_len].decode("utf-8")
    t0 = int.from_bytes(data[23 + xml_len : 31 + xml_len], "little", signed=True)
    body = data[31 + xml_len :]
    whole = len(body) - len(body) % 9
    records = [
        (int.from_bytes(body[i : i + 6], "little"), int.from_bytes(body[i + 6 : i + 8], "little"), body[i + 8])
        for i in range(0, whole, 9)
    ]
    return Log(xml, t0, records, len(body) % 9)
