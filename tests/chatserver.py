"""A real HTTP server on 127.0.0.1 (free port, own thread) that speaks the chat-completions
protocol by replaying a list of replies, and records every request it got."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

REPLIES = json.loads((Path(__file__).parent / "data" / "chat_replies.json").read_text())


@dataclass
class Reply:
    body: Any  # a dict is sent as JSON, a str as it is
    status: int = 200
    delay_s: float = 0.0
    headers: dict[str, str] = field(default_factory=dict)


def recorded(name: str) -> Reply:
    return Reply(REPLIES[name])


def completion(content: str | None = None, tool: tuple[str, Any] | None = None,
               prompt_tokens: int = 100, completion_tokens: int = 10) -> Reply:
    """A reply in the shape vLLM and OpenAI send."""
    message: dict[str, Any] = {"role": "assistant", "content": content}
    if tool is not None:
        args = tool[1] if isinstance(tool[1], str) else json.dumps(tool[1])
        message["tool_calls"] = [{"id": "call_0", "type": "function",
                                  "function": {"name": tool[0], "arguments": args}}]
    return Reply({"id": "chatcmpl-test", "object": "chat.completion", "model": "test-model",
                  "choices": [{"index": 0, "message": message,
                               "finish_reason": "tool_calls" if tool else "stop"}],
                  "usage": {"prompt_tokens": prompt_tokens, "completion_tokens": completion_tokens,
                            "total_tokens": prompt_tokens + completion_tokens}})


def error(status: int, message: str = "error", **headers: str) -> Reply:
    return Reply({"error": {"message": message, "type": "server_error", "code": status}}, status,
                 headers=headers)


class ChatServer:
    def __init__(self, replies: list[Reply]) -> None:
        self.replies = list(replies)
        self.requests: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        self._lock = threading.Lock()
        self._http = ThreadingHTTPServer(("127.0.0.1", 0), self._handler())
        self._http.daemon_threads = True
        self._thread = threading.Thread(target=self._http.serve_forever, args=(0.05,), daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self._http.server_address[1]}/v1"

    def __enter__(self) -> ChatServer:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._http.shutdown()
        self._http.server_close()
        self._thread.join(timeout=5)

    def _next(self, body: dict[str, Any], headers: dict[str, str]) -> Reply:
        with self._lock:
            self.requests.append(body)
            self.headers.append(headers)
            return self.replies.pop(0) if self.replies else error(500, "no more recorded replies")

    def _handler(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:  # keep pytest output clean
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length") or 0)
                raw = self.rfile.read(length)
                if self.path != "/v1/chat/completions":
                    return self._send(error(404, f"no route {self.path}"))
                reply = server._next(json.loads(raw or b"{}"), dict(self.headers.items()))
                time.sleep(reply.delay_s)
                self._send(reply)

            def _send(self, reply: Reply) -> None:
                data = reply.body if isinstance(reply.body, str) else json.dumps(reply.body)
                try:
                    self.send_response(reply.status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data.encode())))
                    for k, v in reply.headers.items():
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(data.encode())
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (the timeout test)

        return Handler
