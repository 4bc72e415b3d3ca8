"""Robot descriptions shipped with coopik (installed as the package ``coopik.urdf``)."""
