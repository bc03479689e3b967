"""Parameter sets as frozen, validated dataclasses (SI)."""
