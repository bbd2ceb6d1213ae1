"""What the site does with a lesson's outputs before myst-nb picks one mime type.

myst-nb keeps every mime type of a display output in a ``mime_bundle`` container
until its ``SelectMimeType`` post-transform (priority 4) chooses one per builder.
This post-transform runs just before it and

* drops the explorers' widget views: without a kernel they render as nothing,
  and rendering them would need a widget manager from a CDN. Each explorer
  follows its widget with a plain image output, its start picture captioned
  that the controls need a kernel; that image stays;
* gives every image its alt text, from the plain-text form of the same output:
  for a matplotlib figure its titles and axis labels (site/kernel_startup.py),
  for an explorer's start picture its caption;
* gives the frame image of every matplotlib JS animation an alt text;
* leaves out the widget state that nbclient saves with an executed notebook
  (myst-nb would embed it in the page for a widget manager the site does not load).
"""

from __future__ import annotations

import re

from docutils import nodes
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util import logging

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
FALLBACK_ALT = "Figure drawn by the code cell above"
ANIMATION_ALT = "Animation frame (use the player's buttons below to play or step it)"
ANIMATION_IMG = re.compile(r'<img id="_anim_img')

logger = logging.getLogger(__name__)


def _is_bundle(node) -> bool:
    return isinstance(node, nodes.container) and node.get("nb_element") == "mime_bundle"


def _plain_text(bundle) -> str | None:
    for child in bundle.children:
        if child.get("mime_type") == "text/plain":
            return child.astext().strip()
    return None


def alt_text(plain: str | None) -> str:
    """The plain-text form when it says something (not a bare ``<Figure ...>`` repr)."""
    if plain and not plain.startswith("<"):
        return plain
    return FALLBACK_ALT


class LessonOutputs(SphinxPostTransform):
    default_priority = 3  # before myst-nb's SelectMimeType (4)

    def run(self, **kwargs) -> None:
        for bundle in list(self.document.findall(_is_bundle)):
            mime_types = [child.get("mime_type") for child in bundle.children]
            if WIDGET_VIEW in mime_types:
                bundle.parent.remove(bundle)
                continue
            alt = alt_text(_plain_text(bundle))
            for image in bundle.findall(nodes.image):
                image.setdefault("alt", alt)
            for raw in list(bundle.findall(nodes.raw)):
                if ANIMATION_IMG.search(raw.astext()):
                    text = ANIMATION_IMG.sub(f'<img alt="{ANIMATION_ALT}" id="_anim_img',
                                             raw.astext())
                    raw.replace_self(nodes.raw(text, text, format=raw["format"]))


def drop_widget_state(app, pagename, templatename, context, doctree) -> None:
    """Before myst-nb (priority 500) adds a page's scripts, remove the widget state."""
    js_files = getattr(app.env, "nb_metadata", {}).get(pagename, {}).get("js_files", {})
    js_files.pop("ipywidgets_state", None)


def setup(app):
    app.add_post_transform(LessonOutputs)
    app.connect("html-page-context", drop_widget_state, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
