// Draft frames while dragging. While a pointer drags a parameter slider, the preview (orbit,
// pan, light) or the time scrub, the states sent ask for a draft: the server renders them
// without multisampling, two to three times faster on a CPU renderer, so the image keeps up
// with the hand. Letting go asks for the full frame. The stage bar's "draft" box turns it off
// (remembered in this browser); with it off every frame is full quality.

const KEY = "toonlab.draftWhileDragging";
const DRAGGABLE = '#controls input[type="range"], #preview, #time-scrub';

export class DraftWhileDragging {
  constructor({ toggle, onRelease }) {
    this.toggle = toggle;
    this.onRelease = onRelease;
    this.dragging = false;
    this.sentDraft = false; // a draft went out during this drag: the release must replace it
    toggle.checked = localStorage.getItem(KEY) !== "off";
    toggle.addEventListener("change", () => localStorage.setItem(KEY, toggle.checked ? "on" : "off"));
    // Capture phase: the camera captures the pointer and the slider is native; both still let
    // the event pass through the document and the window on its way.
    document.addEventListener("pointerdown", (e) => {
      // The primary button or first touch only: a right-click opens a menu that can swallow
      // the pointerup, and a drag that never ends would make every later frame a draft.
      if (e.button !== 0 || !e.isPrimary) return;
      if (e.target instanceof Element && e.target.closest(DRAGGABLE)) this.dragging = true;
    }, true);
    const end = () => {
      if (!this.dragging) return;
      this.dragging = false;
      if (this.sentDraft) {
        this.sentDraft = false;
        this.onRelease();
      }
    };
    window.addEventListener("pointerup", end, true);
    window.addEventListener("pointercancel", end, true);
    window.addEventListener("contextmenu", end, true);
    window.addEventListener("blur", end);
    document.addEventListener("visibilitychange", end);
    // A release the page never heard of (outside the window, say): no button is down any more.
    window.addEventListener("pointermove", (e) => e.buttons === 0 && end(), true);
  }

  /** Whether the state being sent now may be rendered as a draft. */
  take() {
    const draft = this.dragging && this.toggle.checked;
    if (draft) this.sentDraft = true;
    return draft;
  }
}
