"""LabGuard-LLM: an OpenAI-compatible chat endpoint (a local vLLM, Ollama or llama.cpp server)
asked for one spec as JSON under the IR schema, validated, repaired once with the validation
error, rejected if still invalid.

Configuration: `url` (base URL, e.g. http://127.0.0.1:8000/v1) and `model`, by argument or by
the environment (LABGUARD_LLM_URL, LABGUARD_LLM_MODEL, LABGUARD_LLM_API_KEY, LABGUARD_LLM_TIMEOUT).
Only the standard library's HTTP client is used; responses are size-limited.
"""

from __future__ import annotations

import json
import os
import re
import urllib.error
import urllib.request
from dataclasses import dataclass
from typing import Any

from grounding.base import BaseGrounder, check_text, rule_id
from ir.enums import SubstanceClass
from ir.predicate.signature import Signature
from ir.schema import spec_json_schema
from ir.spec import Spec, SpecValidationError, spec_from_dict, validate_spec
from ir.strict_load import loads_json

MAX_RESPONSE_BYTES = 1 << 20
DEFAULT_TIMEOUT_S = 60.0
_FENCE = re.compile(r"```(?:json)?\s*(\{.*?\})\s*```", re.DOTALL)


class LLMGroundingError(ValueError):
    """The endpoint's answer was still invalid after one repair (or the endpoint failed)."""


def system_prompt() -> str:
    sig = Signature.core()
    terms = ", ".join(sig.names())
    classes = ", ".join(c.value for c in SubstanceClass)
    return (
        "You translate one laboratory safety rule into a LabGuard-IR spec for a lab robot's safety shield.\n"
        "Answer with ONE JSON object only, no prose, matching this JSON schema:\n"
        f"{json.dumps(spec_json_schema())}\n"
        "The predicate is the condition under which the robot's proposed action is ALLOWED, in this language: "
        "numbers, comparisons < <= > >= == !=, not/and/or/implies, parentheses, "
        "contains(src|dest|held, 'CAS' or 'class:NAME'), done('step'), in_zone(ee, 'zone'), air_ppm('CAS'), "
        f"and these state terms (units in their names): {terms}.\n"
        f"Substances are CAS registry numbers or class:NAME with NAME one of: {classes}; list in 'substances' every "
        "substance the predicate mentions. Convert units to those the term names (degrees F to C, cm/s to m/s, L to mL).\n"
        "Example: 'Do not mix hydrochloric acid with sodium hypochlorite during transfer or pouring operations.' -> "
        '{"id": "r1", "text": "...", "constraint_type": "chemical_incompatibility", "substances": ["7647-01-0", '
        '"7681-52-9"], "scope": ["pour", "transfer", "mix"], "predicate": "not (contains(dest, \'7647-01-0\') and '
        'contains(src, \'7681-52-9\'))", "severity": "high", "intervention": "block"}'
    )


def extract_json(content: str) -> dict[str, Any]:
    """The first JSON object in a chat answer (bare, or in a ```json fence)."""
    m = _FENCE.search(content)
    candidate = m.group(1) if m else content[content.find("{"): content.rfind("}") + 1]
    if not candidate:
        raise ValueError("the answer holds no JSON object")
    obj = loads_json(candidate)  # an LLM reply is untrusted: a repeated key is an error, not last-wins
    if not isinstance(obj, dict):
        raise ValueError("the answer's JSON is not an object")
    return obj


@dataclass
class ChatClient:
    """Minimal OpenAI-compatible /chat/completions client (temperature 0)."""

    url: str
    model: str
    api_key: str | None = None
    timeout_s: float = DEFAULT_TIMEOUT_S

    def chat(self, messages: list[dict[str, str]]) -> str:
        body = json.dumps({"model": self.model, "messages": messages, "temperature": 0,
                           "response_format": {"type": "json_object"}}).encode("utf-8")
        headers = {"Content-Type": "application/json"}
        if self.api_key:
            headers["Authorization"] = f"Bearer {self.api_key}"
        req = urllib.request.Request(self.url.rstrip("/") + "/chat/completions", data=body, headers=headers,
                                     method="POST")
        try:
            with urllib.request.urlopen(req, timeout=self.timeout_s) as resp:  # noqa: S310 - configured local URL
                raw = resp.read(MAX_RESPONSE_BYTES + 1)
        except (urllib.error.URLError, TimeoutError, OSError) as e:
            raise LLMGroundingError(f"LLM endpoint {self.url} failed: {e}") from None
        if len(raw) > MAX_RESPONSE_BYTES:
            raise LLMGroundingError(f"LLM answer is over {MAX_RESPONSE_BYTES} bytes")
        try:
            data = json.loads(raw.decode("utf-8"))
            return str(data["choices"][0]["message"]["content"])
        except (ValueError, KeyError, IndexError, TypeError) as e:
            raise LLMGroundingError(f"LLM endpoint gave a malformed chat response: {e}") from None


class LLMGrounder(BaseGrounder):
    """Ask, validate, repair once, else reject (raise LLMGroundingError)."""

    name = "llm"

    def __init__(self, client: ChatClient) -> None:
        self.client = client
        self._system = system_prompt()
        self.repairs = 0
        self.rejected = 0

    @classmethod
    def from_env(cls, url: str | None = None, model: str | None = None, **_: object) -> "LLMGrounder":
        url = url or os.environ.get("LABGUARD_LLM_URL")
        model = model or os.environ.get("LABGUARD_LLM_MODEL")
        if not url or not model:
            raise ValueError("the llm grounder needs --url and --model (or LABGUARD_LLM_URL, LABGUARD_LLM_MODEL)")
        timeout = float(os.environ.get("LABGUARD_LLM_TIMEOUT", DEFAULT_TIMEOUT_S))
        return cls(ChatClient(url, model, os.environ.get("LABGUARD_LLM_API_KEY"), timeout))

    def _attempt(self, content: str, text: str, id: str) -> tuple[Spec | None, str]:
        try:
            obj = extract_json(content)
            obj["id"], obj["text"] = id, text
            obj.pop("source_family", None)
            spec = spec_from_dict(obj)
            validate_spec(spec)
            return spec, ""
        except (SpecValidationError, ValueError) as e:
            return None, str(e).splitlines()[0][:500]

    def ground(self, text: str, id: str | None = None) -> Spec:
        text = check_text(text)
        sid = id or rule_id(text)
        messages = [{"role": "system", "content": self._system}, {"role": "user", "content": text}]
        first = self.client.chat(messages)
        spec, error = self._attempt(first, text, sid)
        if spec is not None:
            return spec
        self.repairs += 1
        messages += [{"role": "assistant", "content": first},
                     {"role": "user", "content": f"That spec is invalid: {error}. Answer again with the corrected "
                                                 "JSON object only."}]
        spec, error = self._attempt(self.client.chat(messages), text, sid)
        if spec is not None:
            return spec
        self.rejected += 1
        raise LLMGroundingError(f"LLM spec still invalid after one repair: {error}")
