"""Interchangeable pieces registered by name (analyses, time-step rules, coupling schemes, the
report's statement checks): one decorator factory for every table."""

from __future__ import annotations

from typing import Callable, TypeVar

T = TypeVar("T")


def registrar(table: dict, name_attribute: str | None = None) -> Callable[[str], Callable]:
    """`register = registrar(TABLE)`; then `@register("name")` files the object in TABLE (and
    sets `obj.<name_attribute> = "name"` when asked)."""

    def register(name: str) -> Callable[[T], T]:
        def wrap(obj: T) -> T:
            table[name] = obj
            if name_attribute:
                setattr(obj, name_attribute, name)
            return obj

        return wrap

    return register
