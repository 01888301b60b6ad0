"""A case or study file's data validated into its schema: pydantic's errors become
one-line ``InputError`` exceptions that name the key (dotted, as the user wrote it) and say
what it must be.
"""

from pydantic import ValidationError

from ..errors import InputError

MOVED = {  # keys of earlier versions, and where they are now
    "dynamics.bore_radius": "geometry.bore_radius (one hub radius for the model's body "
                            "compliance, the dynamics inertia and the FE hubs)",
    "fem.bore_radius": "geometry.bore_radius (one hub radius for the model's body compliance, "
                       "the dynamics inertia and the FE hubs)",
}


def validate(cls, data: dict):
    """Validate ``data`` into ``cls``; errors become one-line ``InputError`` exceptions."""
    try:
        return cls.model_validate(data)
    except ValidationError as exc:
        errs = exc.errors()
        err = errs[0]
        field = _field_name(err["loc"])
        # a union (a number or "analytic") fails once per alternative: say them all
        msgs = [e["msg"].replace("Input should", "must").removeprefix("Value error, ")
                for e in errs if _field_name(e["loc"]) == field]
        if err["type"] == "extra_forbidden":
            if field in MOVED:
                raise InputError(field, f"moved: give it as {MOVED[field]}") from None
            raise InputError(field, "unknown key") from None
        if err["type"] == "missing":
            raise InputError(field, "missing required key") from None
        if err["type"] in ("float_type", "int_type") and "input" in err:
            msgs[0] += f", got {type(err['input']).__name__} {err['input']!r}"[:80]
        if not field and ": " in msgs[0]:  # a check across sections names its key itself
            field, msgs[0] = msgs[0].split(": ", 1)
        raise InputError(field, " or ".join(dict.fromkeys(msgs))) from None


def _field_name(loc) -> str:
    """Dotted config path of a pydantic error location, without its union-member tags."""
    return ".".join(str(p) for p in loc if not ("-" in str(p) or "[" in str(p)))
