"""The crane's equations: the girder's modal system, the payload models and their assembly,
and the girder's static closed forms and design quantities."""
