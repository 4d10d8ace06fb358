"""Speed measurements of the bench core (``soft-gripper benchmark`` calls these)."""
