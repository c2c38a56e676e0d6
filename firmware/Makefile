all:
	@echo "firmware: filled by the firmware issue"
clean:
