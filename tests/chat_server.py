"""A loopback HTTP server speaking the OpenAI chat-completions protocol, for the LLM client's
tests: real sockets, scripted failures."""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class ChatServer:
    """Serves ``POST /v1/chat/completions``. Each request takes the next behaviour from
    ``script`` (then ``default``), a tuple:

    - ``("ok",)``: ``n`` choices from ``answer(prompt, i)``; ``("ok", k)`` at most ``k``
    - ``("status", code, headers)``: an error status with an OpenAI-style error body
    - ``("malformed",)``: status 200 with a body that is not JSON
    - ``("slow", seconds)``: waits, then answers as ``ok``
    - ``("drop",)``: closes the connection without a response
    - ``("reset",)``: resets the connection (TCP RST) without a response
    - ``("echo", code)``: with an error code, an error body that quotes the request's
      Authorization header and its key, as careless servers do; with 200, answers that do
      (each ends with ``(answer i)``)

    ``requests`` records each request: time, headers, JSON body; ``max_in_flight`` the most
    requests served at once.
    """

    def __init__(self, answer=None, delay: float = 0.0):
        self.script: list[tuple] = []
        self.default: tuple = ("ok",)
        self.answer = answer or (lambda prompt, i: f"answer {i}")
        self.delay = delay
        self.requests: list[dict] = []
        self.in_flight = 0
        self.max_in_flight = 0
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_POST(self):
                server._serve(self)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    def __enter__(self) -> ChatServer:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()

    def _next(self) -> tuple:
        with self._lock:
            return self.script.pop(0) if self.script else self.default

    def _serve(self, handler: BaseHTTPRequestHandler) -> None:
        length = int(handler.headers.get("Content-Length", 0))
        body = json.loads(handler.rfile.read(length))
        with self._lock:
            self.requests.append(
                {"time": time.monotonic(), "headers": dict(handler.headers), "body": body}
            )
            self.in_flight += 1
            self.max_in_flight = max(self.max_in_flight, self.in_flight)
        try:
            time.sleep(self.delay)
            self._respond(handler, body, self._next())
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client gave up (a timeout test)
        finally:
            with self._lock:
                self.in_flight -= 1

    def _respond(self, handler, body: dict, behaviour: tuple) -> None:
        kind = behaviour[0]
        if kind == "drop":
            handler.close_connection = True
            handler.connection.shutdown(socket.SHUT_RDWR)
            return
        if kind == "reset":
            handler.close_connection = True
            handler.connection.setsockopt(
                socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0)
            )
            handler.connection.close()
            return
        if kind == "echo":
            self._echo(handler, body, behaviour[1])
            return
        if kind == "status":
            _, code, headers = behaviour
            payload = {"error": {"message": f"scripted {code}", "type": "test", "code": code}}
            self._send(handler, code, json.dumps(payload).encode(), headers)
            return
        if kind == "malformed":
            self._send(handler, 200, b'{"id": "x", "choices": [', {})
            return
        if kind == "slow":
            time.sleep(behaviour[1])
        n = body.get("n", 1)
        if kind == "ok" and len(behaviour) > 1:
            n = min(n, behaviour[1])
        prompt = body["messages"][-1]["content"]
        self._answer(handler, body, [self.answer(prompt, i) for i in range(n)])

    def _echo(self, handler, body: dict, code: int) -> None:
        authorization = handler.headers.get("Authorization", "")
        key = authorization.removeprefix("Bearer ")
        said = f"Incorrect API key provided: {key}. You sent Authorization: {authorization}"
        if code == 200:
            self._answer(handler, body, [f"{said} (answer {i})" for i in range(body.get("n", 1))])
            return
        payload = {"error": {"message": said, "type": "test", "code": code}}
        self._send(handler, code, json.dumps(payload).encode(), {})

    def _answer(self, handler, body: dict, contents: list[str]) -> None:
        n = len(contents)
        choices = [
            {
                "index": i,
                "message": {"role": "assistant", "content": content},
                "finish_reason": "stop",
            }
            for i, content in enumerate(contents)
        ]
        payload = {
            "id": "chatcmpl-test",
            "object": "chat.completion",
            "created": 0,
            "model": body["model"],
            "choices": choices,
            "usage": {"prompt_tokens": 1, "completion_tokens": n, "total_tokens": n + 1},
        }
        self._send(handler, 200, json.dumps(payload).encode(), {})

    @staticmethod
    def _send(handler, code: int, data: bytes, headers: dict) -> None:
        handler.send_response(code)
        handler.send_header("Content-Type", "application/json")
        handler.send_header("Content-Length", str(len(data)))
        for k, v in headers.items():
            handler.send_header(k, v)
        handler.end_headers()
        handler.wfile.write(data)
