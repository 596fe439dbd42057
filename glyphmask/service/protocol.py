"""uvicorn's httptools protocol, answering malformed requests in the service's JSON error form.

Its own module, imported by ``glyphmask serve`` only when it serves (not with the command line), and
importable by name: uvicorn pickles its configuration, this class included, for ``--workers N``.
"""

from __future__ import annotations

import json

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol  # ImportError without httptools

__all__ = ["JSONErrorHttpTools"]


def _bad_request(msg: str) -> bytes:
    body = json.dumps({"error": "bad_request", "detail": f"request: {msg} (malformed HTTP)"}).encode()
    return (
        b"HTTP/1.1 400 Bad Request\r\ncontent-type: application/json\r\nconnection: close\r\n"
        b"content-length: " + str(len(body)).encode() + b"\r\n\r\n" + body
    )


class JSONErrorHttpTools(HttpToolsProtocol):
    def send_400_response(self, msg: str) -> None:
        self.transport.write(_bad_request(msg))
        self.transport.close()
