"""GridTopoNet workspace completion and the operational cost map."""
