"""What every router of the API shares: request bodies that refuse unknown fields, and the
HTTP error an invalid input becomes."""

from __future__ import annotations

from fastapi import HTTPException
from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """A request body: a field it does not know is a 422, not ignored."""

    model_config = ConfigDict(extra="forbid")


def bad_input(exc: Exception, status: int = 422) -> HTTPException:
    """``exc``'s message as an HTTP error (422 unless told)."""
    return HTTPException(status_code=status, detail=str(exc))
